loadkit_module(loadkit_arena arena)
target_link_libraries(loadkit_arena PUBLIC Eigen3::Eigen)
