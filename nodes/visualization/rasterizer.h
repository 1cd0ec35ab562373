// A small CPU triangle rasteriser: depth-tested (z-buffer), Gouraud-shaded (Lambert lighting
// plus ambient, evaluated per vertex and interpolated), no back-face culling, so an open
// mesh such as ICT's face area looks right from any side and the depth test alone decides
// what is visible. Pinhole projection as in landmarks.h: x = f·X/Z + cx, y = f·Y/Z + cy, with
// pixel (i, j)'s centre at (i, j). Triangles with a vertex closer than nearZ are skipped.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/face_model/landmarks.h"

namespace dde::visualization {

struct Material {
  cv::Vec3f color{150, 180, 225};  // BGR, a light skin tone
  float ambient = 0.25f;           // share of the colour that no light reaches
  float diffuse = 0.75f;
  // Unit direction towards the light, camera axes (+x right, +y down, -z towards the
  // viewer): above and to the left of the camera, so the shape reads in 3D.
  Eigen::Vector3f toLight = Eigen::Vector3f(-0.3f, -0.4f, -1.0f).normalized();
};

// Sets every pixel of an 8-bit BGR image (faster than cv::Mat::setTo's generic 3-channel
// path, which measured about 3 ms for 1280x480 here).
void fill(cv::Mat& image, const cv::Vec3b& colour);

class Rasterizer {
 public:
  explicit Rasterizer(cv::Size size);

  // Fills the image with a colour and empties the depth buffer.
  void clear(const cv::Vec3b& background);

  // Draws triangles (3 x T vertex indices) of camera-space points and unit normals (3 x V).
  void draw(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
            const Eigen::Matrix3Xi& triangles, const face::Camera& camera, const Material& material);
  // The same with a colour per vertex (3 x V, BGR 0-255, interpolated like the light) in
  // place of material.color.
  void draw(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals, const Eigen::Matrix3Xf& colours,
            const Eigen::Matrix3Xi& triangles, const face::Camera& camera, const Material& material);

  const cv::Mat& image() const { return image_; }  // 8-bit BGR
  // Camera-space depth Z of the nearest surface at pixel (x, y); +infinity where nothing.
  float depthAt(int x, int y) const;

 private:
  void drawTriangles(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
                     const Eigen::Matrix3Xf* colours, const Eigen::Matrix3Xi& triangles,
                     const face::Camera& camera, const Material& material);
  static constexpr float kNearZ = 1.0f;  // cm: nothing in front of the lens is drawn
  cv::Mat image_;
  cv::Mat inverseDepth_;  // CV_32F, 1/Z (interpolates linearly on screen), 0 where empty
};

}  // namespace dde::visualization
