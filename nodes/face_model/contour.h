// The face-contour machinery of paper §6 ("Vertex index update"), shared by the model build
// (which places the candidate lines and measures the sampling fractions) and the landmark
// evaluator (which picks the silhouette per pose). Internal to face_model.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"

namespace dde::face::contour {

// Lines along the subject's right jaw from landmark 0 to the chin, per gap between two
// consecutive contour landmarks (4 lines per gap keeps the gaps between chosen vertices near
// half a centimetre, about the mesh's edge length on the jaw).
inline constexpr int kLinesPerGap = 4;
inline constexpr int kLinesPerSide = 8 * kLinesPerGap;      // right side, without the chin line
inline constexpr int kLineCount = 2 * kLinesPerSide + 1;    // right, chin, left (mirrored)

// The line that passes through contour landmark k (0-16) in the frontal neutral.
inline int lineOfLandmark(int k) { return k * kLinesPerGap; }

// Builds the candidate lines from the neutral (model space) and its unit normals; each
// line's vertices are ordered from the front of the face outwards.
// narrowVertexCount: only vertices below it may be candidates (ICT's narrow face area).
std::vector<ContourLine> buildLines(const Eigen::Matrix3Xd& neutral, const Eigen::Matrix3Xd& normals,
                                    const std::array<int, kLandmarkCount>& landmarkVertices,
                                    const std::vector<int>& mirrorVertex, int narrowVertexCount);

// The silhouette vertex of one line: going outwards from the front, the vertex with the
// smallest |N·V| up to and including the first one that faces away from the camera (so a
// fold farther out, hidden behind the jaw, is never taken). Returns a position in the line.
// cosines: N·V / (|N| |V|) of each line vertex, in line order.
int silhouetteIndex(const std::vector<double>& cosines);

// Samples the projected silhouette curve (2 x L points, L = chosen vertex per line in line
// order) at the arc-length fractions; writes bindings of landmarks 0-16.
void sampleCurve(const Eigen::Matrix2Xd& projected, const std::vector<int>& chosenVertices,
                 const std::array<double, kContourLandmarkCount>& fractions,
                 LandmarkBindings& bindings);

// Arc-length fraction of each line's point along the projected curve (0 at the first line).
std::vector<double> arcFractions(const Eigen::Matrix2Xd& projected);

}  // namespace dde::face::contour
