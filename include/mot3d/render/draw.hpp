#pragma once
/// \file
/// Drawing a frame: in bird's-eye view (no image needed) and on the camera image.

#include <Eigen/Core>

#include "mot3d/render/canvas.hpp"
#include "mot3d/render/projection.hpp"
#include "mot3d/render/scene.hpp"

namespace mot3d::render {

/// Draws bird's-eye views of one size. The metric grid, range rings and their labels are drawn once, at
/// construction, and copied under every frame.
class BevRenderer {
 public:
  explicit BevRenderer(const BevView& view);

  /// The frame's picture: the grid, the ego vehicle at the origin, ground truth in dashed outline, the
  /// detections in thin grey, each track's footprint in its colour with a heading mark (centre to the front
  /// edge), its ID, and its trail.
  [[nodiscard]] Canvas draw(const FrameScene& scene, const Trails& trails, const Layers& layers = {}) const;
  /// The same into `out` (the view's size), reusing its pixels.
  void draw(const FrameScene& scene, const Trails& trails, const Layers& layers, Canvas& out) const;

  [[nodiscard]] const BevView& view() const noexcept { return view_; }

 private:
  BevView view_;
  Canvas background_;
};

/// Draws the frame's boxes on `image` (the camera picture): each box's 12 edges projected with P (KITTI's
/// P2) and clipped at the image and behind the camera; tracks in their colour with the front face crossed
/// and a label, ground truth dashed, detections thin.
void draw_camera(Canvas& image,
                 const Eigen::Matrix<double, 3, 4>& P,
                 const FrameScene& scene,
                 const Layers& layers = {});

}  // namespace mot3d::render
