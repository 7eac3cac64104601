// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Issue 9, "any image size in software": a rendered 1280x720 sequence maps
// in the parallel emulation, and downscaled by 2 (DownscaleImage and
// PinholeCamera::Downscaled, what --downscale / ~downscale do) it maps on the
// device model, which enforces the accelerator's 752x480 design point and
// refuses the full size.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/image_scaling.h"
#include "fpga_depth_mapper/keyframe.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "lib/renderer.h"

namespace fdm {
namespace {

constexpr int kFrames = 4;
constexpr double kFps = 30;

struct Mapped {
  int updates = 0;
  int valid = 0;
  int pixels = 0;
};

// Renders the room at 1280x720 and maps it with `backend`, every image
// downscaled by `factor`.
Mapped MapRoom1280x720(std::shared_ptr<MapUpdateBackend> backend, int factor) {
  const render::SceneSetup setup = render::BuildScene("room", 1, kFrames / kFps);
  const PinholeCamera full = render::DefaultCamera(1280, 720);
  render::RenderOptions ro;
  ro.threads = 2;
  ro.supersample = 1;
  const render::Renderer renderer(setup.scene, full, ro);
  const PinholeCamera camera = full.Downscaled(factor);
  DepthMapper mapper(camera, MappingOptions(), backend);
  Mapped m;
  for (int i = 0; i < kFrames; ++i) {
    const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, i / kFps);
    Frame f;
    f.timestamp = i / kFps;
    f.image = DownscaleImage(rf.image, factor);
    f.camera_to_world = rf.camera_to_world;
    const FrameResult r = mapper.ProcessFrame(f);
    if (r.mapped) {
      ++m.updates;
      EXPECT_FALSE(r.update.fell_back) << r.update.note;
    }
  }
  const auto kf = mapper.current_keyframe();
  m.valid = kf ? kf->CountValid() : 0;
  m.pixels = camera.width * camera.height;
  return m;
}

TEST(ImageSizeSequence, Rendered1280x720MapsInTheParallelEmulation) {
  const Mapped m = MapRoom1280x720(std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2),
                                   1);
  EXPECT_EQ(m.updates, kFrames - 1);
  EXPECT_EQ(m.pixels, 1280 * 720);
  // The first keyframe starts empty: its hypotheses come from the updates.
  EXPECT_GT(m.valid, m.pixels / 10) << "valid points after " << m.updates << " updates";
}

TEST(ImageSizeSequence, DownscaledBy2MapsOnTheDesignPoint) {
  BackendOptions o;
  o.backend = "device-model";
  o.model_hardware = false;
  std::shared_ptr<MapUpdateBackend> device = CreateBackend(o);
  ASSERT_EQ(device->size_limit(), ImageSizeLimit::kDesignPoint);
  EXPECT_NE(ImageSizeProblem(1280, 720, device->size_limit()), "");
  EXPECT_EQ(ImageSizeProblem(640, 360, device->size_limit()), "");
  const Mapped m = MapRoom1280x720(device, 2);
  EXPECT_EQ(m.updates, kFrames - 1);
  EXPECT_EQ(m.pixels, 640 * 360);
  EXPECT_GT(m.valid, m.pixels / 10) << "valid points after " << m.updates << " updates";
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
