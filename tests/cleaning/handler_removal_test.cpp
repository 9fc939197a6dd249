#include <gtest/gtest.h>

#include "support/cleaning_scenes.h"
#include "varen/cleaning/handler_removal.h"
#include "varen/model/error.h"

namespace varen::cleaning {
namespace {

using testing::fraction_kept;
using testing::TaggedScene;

constexpr double kSpacing = 0.005;  // metres between samples, as a scan of a horse from ~2 m
constexpr double kNoise = 0.0015;   // range noise of the capture simulator

// A horse-sized capsule with four 7 cm legs, a 1 cm thin ear-like fin on top of its front and a
// hanging 4 cm tail; and a person-sized capsule 0.8 m in front of it, joined by a 2 cm rope.
struct HorseAndHandler {
  TaggedScene scene;
  explicit HorseAndHandler(bool with_handler = true) {
    scene.capsule("body", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, kSpacing, kNoise);
    for (double x : {-0.5, 0.5})
      for (double z : {-0.15, 0.15})
        scene.capsule("leg", Eigen::Vector3d(x, 0.1, z), Eigen::Vector3d(x, 0.95, z), 0.035, kSpacing, kNoise);
    scene.open_box("ear", Eigen::Vector3d(0.75, 1.38, 0.0), Eigen::Vector3d(0.01, 0.15, 0.08), kSpacing * 0.7, 0.0005);
    scene.cylinder("tail", Eigen::Vector3d(-0.9, 1.2, 0), Eigen::Vector3d(-1.0, 0.7, 0), 0.02, kSpacing, kNoise * 0.5);
    if (!with_handler) return;
    scene.capsule("handler", Eigen::Vector3d(1.85, 0.2, 0.3), Eigen::Vector3d(1.85, 1.6, 0.3), 0.15, kSpacing, kNoise);
    // The rope leaves the front of the body and ends on the handler's surface.
    scene.cylinder("rope", Eigen::Vector3d(0.905, 1.15, 0.05), Eigen::Vector3d(1.72, 1.1, 0.27), 0.01, kSpacing * 0.7,
                   kNoise * 0.3);
  }
  std::vector<int> horse() const {
    std::vector<int> out;
    for (const char* part : {"body", "leg", "ear", "tail"})
      for (int i : scene.indices_of(part)) out.push_back(i);
    return out;
  }
};

TEST(HandlerRemoval, CutsTheRopeAndRemovesTheHandler) {
  HorseAndHandler s;
  const HandlerResult result = remove_handler(s.scene.cloud());
  EXPECT_EQ(result.bodies, 1);
  EXPECT_EQ(result.bridges, 1);
  EXPECT_LE(fraction_kept(s.scene.indices_of("handler"), result.kept), 0.005);
  EXPECT_LE(fraction_kept(s.scene.indices_of("rope"), result.kept), 0.005);
  EXPECT_GE(fraction_kept(s.horse(), result.kept), 0.99);
}

TEST(HandlerRemoval, KeepsThinEarTailAndLegs) {
  HorseAndHandler s;
  const HandlerResult result = remove_handler(s.scene.cloud());
  EXPECT_GE(fraction_kept(s.scene.indices_of("ear"), result.kept), 0.97);
  EXPECT_GE(fraction_kept(s.scene.indices_of("tail"), result.kept), 0.97);
  EXPECT_GE(fraction_kept(s.scene.indices_of("leg"), result.kept), 0.99);
}

TEST(HandlerRemoval, AHorseAloneLosesNothing) {
  HorseAndHandler s(false);
  const HandlerResult result = remove_handler(s.scene.cloud());
  EXPECT_EQ(result.bodies, 0);
  EXPECT_EQ(result.kept.size(), s.scene.points.size());
}

TEST(HandlerRemoval, PriorSurfaceDecidesWhatIsHorse) {
  HorseAndHandler s;
  // The prior: the horse's own samples, shifted by 2 cm as if from a neighbouring frame.
  PriorSurface prior;
  const auto horse = s.scene.indices_of("body");
  prior.vertices.resize(static_cast<Eigen::Index>(horse.size()), 3);
  for (std::size_t k = 0; k < horse.size(); ++k)
    prior.vertices.row(static_cast<Eigen::Index>(k)) =
        (s.scene.points[static_cast<std::size_t>(horse[k])] + Eigen::Vector3d(0.02, 0, 0)).transpose();
  // Legs, ear and tail are absent from this prior on purpose: they lie within its margin only
  // near the body, so only the body part is asserted on.
  const HandlerResult result = remove_handler(s.scene.cloud(), {}, &prior);
  EXPECT_TRUE(result.used_prior);
  EXPECT_LE(fraction_kept(s.scene.indices_of("handler"), result.kept), 0.005);
  EXPECT_LE(fraction_kept(s.scene.indices_of("rope"), result.kept), 0.005);
  EXPECT_GE(fraction_kept(s.scene.indices_of("body"), result.kept), 0.99);
}

TEST(HandlerRemoval, SampleSurfaceCoversFacesAtTheSpacing) {
  PriorSurface surface;
  surface.vertices.resize(3, 3);
  surface.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  surface.faces.resize(1, 3);
  surface.faces << 0, 1, 2;
  const Eigen::MatrixX3d samples = sample_surface(surface, 0.1);
  // Every point of the triangle lies within one spacing of a sample.
  for (double x = 0; x <= 1; x += 0.05)
    for (double y = 0; x + y <= 1; y += 0.05) {
      const Eigen::RowVector3d p(x, y, 0);
      EXPECT_LE((samples.rowwise() - p).rowwise().norm().minCoeff(), 0.1);
    }
  surface.faces(0, 2) = 3;
  EXPECT_THROW(sample_surface(surface, 0.1), Error);
}

}  // namespace
}  // namespace varen::cleaning
