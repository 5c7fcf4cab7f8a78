#include "sim/scene.h"

namespace breathcam::sim {

Scene::Scene(const SceneSpec& s) : spec_(s) {
  const Eigen::Vector2d c = s.phantom.center;
  const double x0 = c.x() - 0.45 * s.mattress_size.x(), x1 = c.x() + 0.55 * s.mattress_size.x();
  const double y0 = c.y() - 0.5 * s.mattress_size.y(), y1 = c.y() + 0.5 * s.mattress_size.y();
  // The mattress top is its own mesh so that IR can texture it with the board.
  mattress_top_ = make_floor(x0, y0, x1, y1, 0.0, 1);
  TriMesh box = make_box({x0, y0, -s.mattress_thickness_m}, {x1, y1, 0.0});
  // Drop the box's top (faces 2, 3 of make_box: z = max) and keep the sides.
  for (size_t f = 0; f < box.faces.size(); ++f)
    if (f != 2 && f != 3) bed_.faces.push_back(box.faces[f]);
  bed_.vertices = box.vertices;
  append(bed_, make_box({x0 + 0.05, y0 + 0.05, s.floor_z_m + 0.3},
                        {x1 - 0.05, y1 - 0.05, -s.mattress_thickness_m}));
  floor_ = make_floor(c.x() - 3, c.y() - 3, c.x() + 3, c.y() + 3, s.floor_z_m, 4);
  for (const Roi& b : s.boxes) append(boxes_, make_box(b.min, b.max));
  if (s.patient) {
    torso_ = std::make_unique<TorsoPhantom>(s.phantom);
    const Eigen::Vector3d& r = s.phantom.head_radii;
    // Resting on the mattress, sunk in by a fifth of its height.
    if (s.head)
      head_ = make_ellipsoid({c.x() + s.phantom.half_length_m + 0.8 * r.x(), c.y(), 0.8 * r.z()}, r,
                             16, 32);
  }
}

void Scene::render(const std::vector<Eigen::Vector3d>& torso_vertices, const SimCamera& cam,
                   DepthRender& out) const {
  out.reset(cam.intrinsics.width, cam.intrinsics.height);
  const auto& T = cam.world_to_camera;
  const auto& K = cam.intrinsics;
  if (torso_) {
    rasterize(torso_vertices, torso_->faces(), kTorso, T, K, out);
    rasterize(head_.vertices, head_.faces, kHead, T, K, out);
  }
  if (!boxes_.faces.empty()) rasterize(boxes_.vertices, boxes_.faces, kTorso, T, K, out);
  rasterize(mattress_top_.vertices, mattress_top_.faces, kMattressTop, T, K, out);
  rasterize(bed_.vertices, bed_.faces, kBed, T, K, out);
  rasterize(floor_.vertices, floor_.faces, kFloor, T, K, out);
  out.finish();
}

}  // namespace breathcam::sim
