loadkit_module(loadkit_nets nets)
target_link_libraries(loadkit_nets PUBLIC loadkit_engine)
find_package(Threads REQUIRED)
target_link_libraries(loadkit_nets PUBLIC Threads::Threads)
