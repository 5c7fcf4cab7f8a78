#pragma once
/// The simulated ICU bed: mattress (its top is the reference plane z = 0),
/// bed and floor, a torso phantom and a head, and optionally the calibration
/// board lying on the mattress.
#include <memory>
#include <optional>
#include <vector>

#include "io/types.h"
#include "sim/camera.h"
#include "sim/mesh.h"
#include "sim/phantom.h"
#include "sim/rasterize.h"

namespace breathcam::sim {

enum Material : uint8_t {
  kMattressTop = 0,  ///< the plane z = 0, where the board lies
  kBed = 1,          ///< mattress sides and bed frame
  kFloor = 2,
  kTorso = 3,
  kHead = 4,
};

struct SceneSpec {
  bool patient = true;  ///< torso (and head) on the bed
  bool head = true;     ///< with the patient: a head beyond the torso
  /// Static boxes standing on the mattress (min.z = 0), for checks of known volume.
  std::vector<Roi> boxes;
  PhantomShape phantom = PhantomShape::infant();
  std::optional<Board> board;     ///< printed board on the mattress, world origin at its corner
  double board_margin_m = 0.015;  ///< white paper around the printed squares
  Eigen::Vector2d mattress_size{1.2, 0.6};  ///< along x (the body) and y, metres
  double mattress_thickness_m = 0.12;
  double floor_z_m = -0.85;  ///< floor height below the mattress top
};

class Scene {
 public:
  explicit Scene(const SceneSpec& spec);
  const SceneSpec& spec() const { return spec_; }
  /// nullptr when the scene has no patient.
  const TorsoPhantom* torso() const { return torso_.get(); }

  /// Clean depth of the scene with the torso at `torso_vertices` (ignored when
  /// there is no patient).
  void render(const std::vector<Eigen::Vector3d>& torso_vertices, const SimCamera& cam,
              DepthRender& out) const;

 private:
  SceneSpec spec_;
  std::unique_ptr<TorsoPhantom> torso_;
  TriMesh mattress_top_, bed_, floor_, head_, boxes_;
};

}  // namespace breathcam::sim
