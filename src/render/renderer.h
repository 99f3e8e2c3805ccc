// Ray-traced rendering of a Scene (Embree 3 inside; no Embree types here).
#pragma once

#include <memory>

#include "core/types.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/scene.h"

namespace bigrasp::render {

struct RenderOptions {
  Vec3 background{1.0, 1.0, 1.0};  // white; Vec3(0.94, 0.94, 0.94) is a light grey
  /// Samples per pixel along each axis: 1 = none, 2 = 2x2 supersampling (antialiasing), up to 4.
  int supersample = 2;
  /// Adaptive supersampling: trace one ray per pixel first and supersample only pixels whose
  /// neighbourhood changes (edges, silhouettes, shadow borders). Flat regions then cost 1 ray.
  bool adaptive = true;
  bool shadows = true;
  /// Ambient (hemispherical, brighter from the image's top) and the two lights' weights.
  double ambient = 0.32;
  double key_light = 0.55;  // directional light fixed to the camera (from upper left, behind)
  double headlight = 0.28;  // light from the eye
  double specular = 0.18;
  /// Key light direction towards the light, in camera frame V (x right, y down, z forward).
  Vec3 key_light_dir_V{-0.45, -0.75, -0.5};
  /// Strength in [0, 1] of dark outlines at silhouettes and creases (0: none).
  double outline = 0.55;
  /// Maximum translucent layers a ray passes through before the rest counts as opaque.
  int max_layers = 12;
};

/// Renders `scene` seen by `camera` into a camera.width x camera.height image. Lighting is
/// ambient + key light (with optional shadows) + headlight + a little specular; shading is
/// two-sided. Rows are rendered in parallel with TBB; the output does not depend on the thread
/// count (each pixel is a pure function of scene and camera). An empty scene gives the background.
/// Throws Error for a non-positive image size or supersample outside [1, 4].
Image RenderScene(const Scene& scene, const Camera& camera, const RenderOptions& options = {});

/// Builds the ray-tracing structure of `scene` once and renders any number of views of it (several
/// cameras for Tile). Holds a reference: `scene` must outlive this object and not change while it
/// exists. Render() is const and may be called from several threads. Same output as RenderScene.
class SceneRenderer {
 public:
  explicit SceneRenderer(const Scene& scene);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  Image Render(const Camera& camera, const RenderOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp::render
