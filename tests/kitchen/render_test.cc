#include "kitchen/render.h"

#include <gtest/gtest.h>

#include <memory>

#include "arena/alloc_counter.h"
#include "kitchen/observation.h"
#include "kitchen/step.h"

namespace {

TEST(Render, EveryObjectOfEveryTaskHasAMesh) {
  for (int t = 0; t < kitchen::kNumTasks; ++t) {
    auto m = std::make_unique<kitchen::Model>(
        kitchen::build_model(static_cast<kitchen::TaskId>(t), kitchen::KitchenConfig{}));
    auto r = std::make_unique<kitchen::Renderer>();
    kitchen::renderer_init(*r, *m);
    for (int id = 0; id < m->num_objects; ++id) {
      const kitchen::ObjectMeshes& om = r->meshes.obj[id];
      EXPECT_GT(om.part[kitchen::kPartBody].num_triangles, 0u)
          << kitchen::type_name(m->objects[id].type);
      if (m->objects[id].num_slices > 0) {
        EXPECT_GT(om.part[kitchen::kPartSliced].num_triangles, 0u);
      }
      if (kitchen::catalog(m->objects[id].type).flags & kitchen::kOpenable) {
        EXPECT_GT(om.part[kitchen::kPartDoor].num_triangles, 0u);
      }
    }
    // low-poly budget: a few thousand triangles for the whole kitchen
    EXPECT_LT(r->meshes.total_triangles, 8000u) << kitchen::task_slug(m->task);
    EXPECT_LT(r->mem.high_water(), r->mem.capacity());
  }
}

TEST(Render, GrayMatchesRgbAndIdsMatchInstances) {
  kitchen::KitchenConfig cfg;
  auto m = std::make_unique<kitchen::Model>(kitchen::build_model(kitchen::TaskId::CookPotato, cfg));
  auto d = std::make_unique<kitchen::Data>();
  kitchen::reset_at_spawn(*m, *d, 1, 40);
  auto r = std::make_unique<kitchen::Renderer>();
  kitchen::renderer_init(*r, *m);
  std::vector<std::uint8_t> rgb(3 * kitchen::kImageSize * kitchen::kImageSize);
  kitchen::render(*m, *d, *r, rgb.data());
  int drawn = 0;
  for (int i = 0; i < kitchen::kImageSize * kitchen::kImageSize; ++i) {
    ASSERT_EQ(r->gray[i], engine::luma_bt601(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
    ASSERT_LE(r->ids[i], m->num_objects);
    drawn += r->ids[i] != 0;
  }
  EXPECT_GT(drawn, kitchen::kImageSize * kitchen::kImageSize / 2) << "a kitchen fills the view";
}

TEST(Render, GeometricModeKeepsTheKitchensOrder) {
  kitchen::KitchenConfig cfg;
  cfg.visibility = kitchen::Visibility::Geometric;
  auto m = std::make_unique<kitchen::Model>(kitchen::build_model(kitchen::TaskId::ToastBread, cfg));
  auto d = std::make_unique<kitchen::Data>();
  auto r = std::make_unique<kitchen::Renderer>();
  kitchen::renderer_init(*r, *m);
  auto obs = std::make_unique<kitchen::Observation>();
  int checked = 0;
  for (int spawn = 0; spawn < kitchen::kNumSpawns && checked < 5; spawn += 7) {
    kitchen::reset_at_spawn(*m, *d, 2, spawn);
    const kitchen::VisibleList before = d->visible;
    kitchen::observe(*m, *d, *r, *obs);
    ASSERT_EQ(obs->num_visible, static_cast<int>(before.size()));
    for (int k = 0; k < obs->num_visible; ++k) EXPECT_EQ(obs->ids[k], before[k]);
    checked += obs->num_visible > 0;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
