// The dynamic expression model (DEM, paper §3.1 and §6 "Face tensor preparation") built from
// ICT-FaceKit: the face area of the ICT mesh as a linear model
//
//   B(u)·e = neutral + Σ_i u_i I_i + Σ_j e_j E_j        (model space, centimetres)
//
// with identity modes I_i (pre-scaled by ICT: u_i ~ N(0,1)) and 53 ARKit-named expression
// deltas E_j (e_j in [0,1], the same for every identity). A FaceModel is immutable data: the
// mesh, the bases, the 68 landmark definitions and the face-contour candidate lines. Per-frame
// work goes through LandmarkEvaluator (landmarks.h), which touches only the vertices the
// landmarks need; mesh() evaluates all face-area vertices for rendering.
//
// Coordinates. Model space is ICT's space turned 180° about its x axis so that it matches an
// OpenCV camera: +x is the subject's left (the image's right), +y points down (towards the
// chin), +z points from the face into the head (away from the camera). A face with rotation
// R = identity therefore looks straight into a camera at the origin that looks along +z, and a
// camera-space point (X, Y, Z), Z > 0, projects to x = f·X/Z + cx, y = f·Y/Z + cy in pixels
// (y down). The origin is ICT's (inside the head, behind the nose); units are centimetres.
//
// Eyeballs. Beside the face area the model carries ICT's two eyeballs (geometry parts "Eyeball
// left/right": the outer shell with the cornea bulge, "Sclera" in ICT's eyeball details) as
// rigid meshes for drawing: they sit behind the face area's eye openings and turn about their
// centres by the tracked gaze (eyeRotation()). They take no part in landmarks or fitting.
//
// Files. FaceModel::build() reads an ICT-FaceKit folder (this project's
// ../shared/data/ict-face-model or the original FaceXModel folder: only `v` and `f` lines of
// the OBJ files are read) and save() writes a compact versioned binary file (".ddem") with a
// checksum; load() reads it back. `dde model build` does both (see tools/dde/cmd_model.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dde::face {

// A missing, truncated, corrupt or incompatible model file or ICT folder. The message is one
// sentence that names the file and says what was expected.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kLandmarkCount = 68;      // iBUG 300-W / Multi-PIE markup
inline constexpr int kContourLandmarkCount = 17;  // landmarks 0-16 (jaw line), move with pose
inline constexpr int kExpressionCount = 53;    // ICT-FaceKit expression shapes

// $DDE_FACE_MODEL if set, else <the build directory>/face_model.ddem (the file
// `dde model build` writes by default).
std::filesystem::path defaultModelPath();

// Where build() looks by default: dde::dataDir() / "ict-face-model".
std::filesystem::path defaultIctFolder();

// One line of face-contour candidates (paper §6, Fig. 4a): vertices across the cheek or jaw,
// ordered from the inner (front of the face) end to the outer end. Per pose the silhouette
// picks one vertex from each line; lines are ordered along the jaw from the subject's right
// temple (landmark 0) over the chin (landmark 8) to the left temple (landmark 16).
struct ContourLine {
  std::vector<int> vertices;
};

// The side of an eye, the subject's: left is model +x (landmarks 42-47), right is -x (36-41).
enum class EyeSide { kLeft = 0, kRight = 1 };

// One eyeball (see "Eyeballs" above), model space, mean identity. ICT's own iris mesh is a
// textured inner shell under a transparent cornea, so a renderer without textures colours the
// iris by the angle from `forward` instead (the cornea covers about 28° around it).
struct Eyeball {
  Eigen::Matrix3Xf vertices;      // 3 x n (ICT: 770 per eye)
  Eigen::Matrix3Xi triangles;     // 3 x t, indices into vertices, wound outwards
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();   // of the sphere fitted to the sclera
  Eigen::Vector3f forward = -Eigen::Vector3f::UnitZ();  // unit: centre to the cornea's apex at rest
  float radius = 0;               // of the sclera sphere, cm
  // The eyeball's translation per identity mode (3 x identityCount): the mean of ICT's
  // identity deltas over its vertices, so it moves with the identity-deformed eye socket.
  Eigen::Matrix3Xf identityShift;
};

// The eyeball rotation, model space, for a gaze yaw and pitch in radians in the convention of
// tracking::EyeGaze (yaw > 0 towards the subject's left = +x, pitch > 0 up = -y): it takes the
// straight-out direction -z to (sin yaw·cos pitch, -sin pitch, -cos yaw·cos pitch). It is
// Ry(-yaw)·Rx(-pitch), turning first up/down, then sideways, with no roll.
Eigen::Matrix3d eyeRotation(double yaw, double pitch);

class FaceModel {
 public:
  // Called during build() with (files read, files in total).
  using Progress = std::function<void(int done, int total)>;

  // Reads a model file written by save(). Throws ModelError naming the file when it is
  // missing, truncated, corrupt (checksum) or of another format version.
  static FaceModel load(const std::filesystem::path& file);

  // Builds the model from an ICT-FaceKit folder keeping the first identityCount identity
  // modes (1..100). Throws ModelError naming the folder or file when something is missing or
  // malformed.
  static FaceModel build(const std::filesystem::path& ictFolder, int identityCount,
                         const Progress& progress = {});

  // Writes the binary model file (atomically: a temporary file renamed into place).
  void save(const std::filesystem::path& file) const;

  int vertexCount() const { return static_cast<int>(neutral_.cols()); }  // face area: 9409
  int identityCount() const { return static_cast<int>(identityBasis_.cols()); }
  static constexpr int expressionCount() { return kExpressionCount; }

  // ICT expression names in the order of e ("browDown_L", ..., "noseSneer_R").
  const std::vector<std::string>& expressionNames() const { return expressionNames_; }
  // Index of an expression name in e, or -1.
  int expressionIndex(const std::string& name) const;

  // The mesh: neutral positions (3 x V), triangles (3 x T, vertex indices; ICT's quads split).
  const Eigen::Matrix3Xf& neutral() const { return neutral_; }
  const Eigen::Matrix3Xi& triangles() const { return triangles_; }

  // Bases, one column per mode; rows are x0 y0 z0 x1 y1 z1 ... (3V rows).
  const Eigen::MatrixXf& identityBasis() const { return identityBasis_; }
  const Eigen::MatrixXf& expressionBasis() const { return expressionBasis_; }

  // The 68 landmark vertices of the ICT README (contour ones are the frontal choice); the
  // internal landmarks 17-67 always use these vertices.
  const std::array<int, kLandmarkCount>& landmarkVertices() const { return landmarkVertices_; }

  // Where the labellers place each internal landmark beside its vertex (3 x 68, model space,
  // cm; zero for the contour 0-16, which slides): the median over the training photos of the
  // labelled point minus the fit without expression (`dde model offsets`). Without them the
  // fits' expressions stood in for the labelling convention: mouthFrown, browDown, cheekSquint
  // and noseSneer at 0.2-0.3 on ordinary faces (docs/expressions.md, stage 8). Landmark
  // evaluation adds them; the mesh does not.
  const Eigen::Matrix3Xd& landmarkOffsets() const { return landmarkOffsets_; }
  // Throws ModelError unless OFFSETS is 3 x 68, finite and zero on the contour.
  void setLandmarkOffsets(const Eigen::Matrix3Xd& offsets);

  // Contour candidate lines and, per contour landmark 0-16, its arc-length fraction in [0,1]
  // along the projected silhouette curve (measured on the frontal neutral at build time).
  const std::vector<ContourLine>& contourLines() const { return contourLines_; }
  const std::array<double, kContourLandmarkCount>& contourFractions() const {
    return contourFractions_;
  }

  // Left/right mirror partner of every vertex (x -> -x), from the symmetric ICT topology.
  const std::vector<int>& mirrorVertex() const { return mirrorVertex_; }

  // Model-space position of one vertex for identity u (size identityCount()) and expression
  // e (size 53). Either may be empty, meaning zeros.
  Eigen::Vector3d vertex(int index, const Eigen::VectorXd& u, const Eigen::VectorXd& e) const;

  // Every face-area vertex in model space (3 x V), for rendering and export.
  Eigen::Matrix3Xd mesh(const Eigen::VectorXd& u, const Eigen::VectorXd& e) const;

  // Per-vertex unit normals of a mesh with this model's triangles (outward, area-weighted).
  Eigen::Matrix3Xd vertexNormals(const Eigen::Matrix3Xd& vertices) const;

  // The subject's left or right eyeball (see Eyeball).
  const Eyeball& eyeball(EyeSide side) const { return eyeballs_[static_cast<int>(side)]; }
  // An eyeball's vertices (3 x n, model space) for identity u (empty: mean identity), turned
  // by eyeRotation(yaw, pitch) about its centre.
  Eigen::Matrix3Xf eyeballMesh(EyeSide side, const Eigen::VectorXd& u, double yaw, double pitch) const;
  // An eyeball's centre for identity u (empty: mean identity).
  Eigen::Vector3f eyeballCentre(EyeSide side, const Eigen::VectorXd& u) const;

  // Fraction of the identity variance of the 68 landmark positions (frontal ones) that the
  // first n modes of the ICT folder explain, n = 1..100, measured at build time (u ~ N(0,1)
  // makes mode i's variance |I_i restricted to the landmarks|²); stored in the model file.
  // Entry n-1 is the figure for keeping n modes (75 modes: 99.2%).
  const std::vector<double>& landmarkVarianceExplained() const { return landmarkVarianceExplained_; }

  // How a fit to the 68 landmarks treats the expressions (landmark_expressions.h), derived
  // once after build() and load(). Per expression, the upper bound of its weight in a landmark
  // fit: 1, or 0 for the shapes the landmarks cannot tell (eyeLook*, cheekPuff).
  const Eigen::VectorXd& landmarkExpressionBounds() const { return landmarkExpressionBounds_; }
  // Per expression, how far it moves the 68 landmarks of the frontal mean face at full weight
  // (the norm of their image-plane motion, x and y), centimetres.
  const Eigen::VectorXd& expressionLandmarkMotion() const { return expressionLandmarkMotion_; }
  // The larger side of the frontal mean face's landmark box (x, y), centimetres.
  double frontalLandmarkSize() const { return frontalLandmarkSize_; }

 private:
  friend class FaceModelIo;
  friend class LandmarkEvaluator;
  // Derived data for the landmark evaluator, recomputed after build() and load().
  void prepareLandmarkData();
  // Sets contourFractions_ from the frontal neutral's silhouette (build time).
  void measureContourFractions();
  static std::string identityFileName(int index);
  void checkSizes(const Eigen::VectorXd& u, const Eigen::VectorXd& e) const;

  Eigen::Matrix3Xf neutral_;
  Eigen::Matrix3Xi triangles_;
  Eigen::MatrixXf identityBasis_;
  Eigen::MatrixXf expressionBasis_;
  std::vector<std::string> expressionNames_;
  std::array<int, kLandmarkCount> landmarkVertices_{};
  Eigen::Matrix3Xd landmarkOffsets_ = Eigen::Matrix3Xd::Zero(3, kLandmarkCount);
  std::vector<ContourLine> contourLines_;
  std::array<double, kContourLandmarkCount> contourFractions_{};
  std::vector<int> mirrorVertex_;
  std::vector<double> landmarkVarianceExplained_;
  std::array<Eyeball, 2> eyeballs_;  // EyeSide order
  Eigen::VectorXd landmarkExpressionBounds_, expressionLandmarkMotion_;
  double frontalLandmarkSize_ = 0;

  // Vertices landmarks can use (internal ones and every contour candidate), their slot, and
  // the linearised area-weighted normals there: neutral (3 x C), per identity mode and per
  // expression (3C x N and 3C x 53 deltas). See landmarks.h on linearised normals.
  std::vector<int> landmarkSlotVertices_;
  std::vector<int> slotOfVertex_;
  Eigen::MatrixXd slotIdentityDeltas_;    // 3C x N
  // Row-major: a vertex's three rows are contiguous (vertexPosition reads them per landmark).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> slotExpressionDeltas_;  // 3C x 53
  Eigen::Matrix3Xd slotNeutralNormals_;
  Eigen::MatrixXd slotIdentityNormalDeltas_;
  // Per slot 6 rows (position xyz, raw normal xyz), one column per expression, in single
  // precision: the silhouette search streams it once per pose, and only picks vertices.
  Eigen::MatrixXf slotExpressionSilhouetteRows_;
};

// The model file PATH (empty: defaultModelPath()), loaded once for every node that names it
// (framework/shared_file.h).
std::shared_ptr<const FaceModel> sharedFaceModel(const std::filesystem::path& path);

}  // namespace dde::face
