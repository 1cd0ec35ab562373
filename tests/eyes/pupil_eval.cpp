// pupil_eval: the pupil locator and the gaze of nodes/eyes against MediaPipe FaceLandmarker's
// iris points and eyeLook* scores on a clip (a tool, not a test).
//
//   pupil_eval --video CLIP.mp4 --mediapipe NAME.csv.gz [--record RUN.jsonl] [--model F.ddem]
//              [--dump frames.csv] [--images DIR]
//
// Without --record the eye landmarks are MediaPipe's own (its mesh mapped to iBUG 68 with the
// correspondence of shared/tools/score_blend.py), which measures the pupil locator alone.
// With --record (a JsonlRecorder file of `dde run graphs/video.yaml` on the same clip) the eye
// landmarks, head pose and focal length are the tracker's, the model landmarks the mean
// identity's, and the gaze and eyeLook weights are compared as well.
// Prints per eye: pupil error (distance to MediaPipe's iris centre over MediaPipe's corner
// distance) median and p90; correlation of the pupil's horizontal / vertical offset in the eye
// (from the corner midpoint, along / across the corner line, in eye widths) with MediaPipe's
// iris offset; per eyeLook name the correlation with MediaPipe's same name and mirrored name.
#include <yaml-cpp/yaml.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "nodes/eyes/gaze.h"
#include "nodes/eyes/pupil.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "tools/dde/reference_compare.h"

namespace {

using namespace dde;
using compare::correlation;
using compare::percentile;

// iBUG 36-47 -> MediaPipe indices (shared/tools/score_blend.py's MAP).
const int kMpEye[12] = {33, 160, 158, 133, 153, 144, 362, 385, 387, 263, 373, 380};
const char* kLook[8] = {"eyeLookInLeft",  "eyeLookOutLeft",  "eyeLookUpLeft",  "eyeLookDownLeft",
                        "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight", "eyeLookDownRight"};

struct MpFrame {
  std::map<std::string, double> scores;
  Eigen::Matrix2Xd points;  // 2 x 478
};

std::map<int, MpFrame> readMediapipe(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + path);
  std::string text;
  char buffer[1 << 16];
  int n;
  while ((n = gzread(f, buffer, sizeof buffer)) > 0) text.append(buffer, n);
  gzclose(f);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) head.push_back(c);
  }
  std::map<int, MpFrame> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    if (cells.size() < 3 + 52 + 956 || cells[2] != "0") continue;
    MpFrame m;
    for (int k = 0; k < 52; ++k) m.scores[head[3 + k]] = std::stod(cells[3 + k]);
    m.points.resize(2, 478);
    for (int k = 0; k < 478; ++k) {
      m.points(0, k) = std::stod(cells[55 + 2 * k]);
      m.points(1, k) = std::stod(cells[56 + 2 * k]);
    }
    out[std::stoi(cells[0])] = std::move(m);
  }
  return out;
}

struct RecFrame {
  Eigen::Matrix2Xd landmarks;
  face::RigidPose pose;
  double focal = 0;
};

std::map<int, RecFrame> readRecord(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<int, RecFrame> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const YAML::Node o = YAML::Load(line);
    const YAML::Node faces = o["faces"];
    if (!faces || faces.size() == 0) continue;
    const YAML::Node face = faces[0];
    RecFrame r;
    r.landmarks.resize(2, 68);
    for (int k = 0; k < 68; ++k) {
      r.landmarks(0, k) = face["landmarks"][k][0].as<double>();
      r.landmarks(1, k) = face["landmarks"][k][1].as<double>();
    }
    const YAML::Node q = face["rotation"];
    r.pose.rotation = Eigen::Quaterniond(q[0].as<double>(), q[1].as<double>(), q[2].as<double>(), q[3].as<double>());
    for (int k = 0; k < 3; ++k) r.pose.translation[k] = face["translation"][k].as<double>();
    r.focal = face["focal"].as<double>();
    out[o["frame"].as<int>()] = std::move(r);
  }
  return out;
}


// Offset of a point in the eye from the corner midpoint, along / across the corner line, in
// eye widths.
Eigen::Vector2d eyeOffset(const Eigen::Vector2d& p, const Eigen::Vector2d& c0, const Eigen::Vector2d& c3) {
  const double w = (c3 - c0).norm();
  const Eigen::Vector2d u = (c3 - c0) / w, v(-u.y(), u.x());
  const Eigen::Vector2d d = p - 0.5 * (c0 + c3);
  return {d.dot(u) / w, d.dot(v) / w};
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> args;
  for (int i = 1; i + 1 < argc; i += 2) args[argv[i]] = argv[i + 1];
  if (!args.count("--video") || !args.count("--mediapipe")) {
    std::cerr << "usage: pupil_eval --video CLIP.mp4 --mediapipe NAME.csv.gz [--record RUN.jsonl] "
                 "[--model F.ddem] [--dump frames.csv] [--images DIR]\n";
    return 2;
  }
  try {
    const auto mp = readMediapipe(args["--mediapipe"]);
    std::map<int, RecFrame> rec;
    const bool withRecord = args.count("--record") > 0;
    if (withRecord) rec = readRecord(args["--record"]);
    std::unique_ptr<face::FaceModel> model;
    std::unique_ptr<face::LandmarkEvaluator> evaluator;
    if (withRecord) {
      // Only the mean identity's landmarks are needed: without --model, build a one-mode model
      // from the ICT folder (a second or two).
      model = std::make_unique<face::FaceModel>(args.count("--model")
                                                    ? face::FaceModel::load(args["--model"])
                                                    : face::FaceModel::build(face::defaultIctFolder(), 1));
      evaluator = std::make_unique<face::LandmarkEvaluator>(*model);
    }
    cv::VideoCapture video(args["--video"]);
    if (!video.isOpened()) throw std::runtime_error("cannot open " + args["--video"]);
    std::ofstream dump;
    if (args.count("--dump")) {
      dump.open(args["--dump"]);
      dump << "frame,eye,found,x,y,mpx,mpy,width,error,offx,offy,mpoffx,mpoffy,ourmpoffx,ourmpoffy,yaw,pitch,contrast,opening";
      for (const char* n : kLook) dump << ',' << n << ",mp_" << n;
      dump << '\n';
    }
    const std::string imageDir = args.count("--images") ? args["--images"] : "";
    if (!imageDir.empty()) std::filesystem::create_directories(imageDir);

    std::vector<double> error[2], offX[2], offY[2], mpOffX[2], mpOffY[2];
    int found[2] = {0, 0}, tried[2] = {0, 0};
    std::vector<double> ours[8], theirs[8], theirsMirrored[8];
    std::vector<double> yawAll, mpYaw, pitchAll, mpPitch;
    double seconds = 0;
    int calls = 0;
    cv::Mat frame, gray;
    for (int index = 0; video.read(frame); ++index) {
      const auto m = mp.find(index);
      if (m == mp.end()) continue;
      const auto r = rec.find(index);
      if (withRecord && r == rec.end()) continue;
      cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      Eigen::Matrix2Xd landmarks = Eigen::Matrix2Xd::Zero(2, 68);
      Eigen::Matrix2Xd mpEye(2, 12);
      for (int k = 0; k < 12; ++k) mpEye.col(k) = m->second.points.col(kMpEye[k]);
      if (withRecord) {
        landmarks = r->second.landmarks;
      } else {
        landmarks.middleCols<12>(36) = mpEye;
      }
      face::Camera camera;
      Eigen::Matrix3Xd modelPoints;
      if (withRecord) {
        camera.focal = r->second.focal;
        camera.principalPoint = {0.5 * (gray.cols - 1), 0.5 * (gray.rows - 1)};
        const Eigen::VectorXd e = Eigen::VectorXd::Zero(face::kExpressionCount);
        modelPoints = evaluator->modelPoints(e, evaluator->bindings(e, r->second.pose, camera));
      }
      tracking::EyeGaze gaze[2];
      eyes::EyeObservation seen[2];
      for (int eye = 0; eye < 2; ++eye) {  // 0: subject's right (36-41), 1: left (42-47)
        const bool left = eye == 1;
        const auto t0 = std::chrono::steady_clock::now();
        seen[eye] = eyes::locatePupil(gray, eyes::eyeLandmarks(landmarks, left));
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ++calls;
        if (withRecord && seen[eye].found) {
          gaze[eye] = eyes::gazeFromPupil(seen[eye].pupil, left, r->second.pose, camera, modelPoints, &landmarks);
        }
        // MediaPipe's iris centre nearest this eye's MediaPipe corners' midpoint.
        const Eigen::Vector2d c0 = mpEye.col(6 * eye), c3 = mpEye.col(6 * eye + 3);
        const Eigen::Vector2d mid = 0.5 * (c0 + c3);
        const Eigen::Vector2d i468 = m->second.points.col(468), i473 = m->second.points.col(473);
        const Eigen::Vector2d iris = (i468 - mid).norm() < (i473 - mid).norm() ? i468 : i473;
        const double width = (c3 - c0).norm();
        ++tried[eye];
        double err = NAN;
        const Eigen::Vector2d mpOff = eyeOffset(iris, c0, c3);
        Eigen::Vector2d off(NAN, NAN), ourMpOff(NAN, NAN);  // ours in our / MediaPipe's eye frame
        if (seen[eye].found) ourMpOff = eyeOffset(seen[eye].pupil, c0, c3);
        if (seen[eye].found) {
          ++found[eye];
          err = (seen[eye].pupil - iris).norm() / width;
          error[eye].push_back(err);
          const Eigen::Vector2d o0 = landmarks.col(36 + 6 * eye), o3 = landmarks.col(39 + 6 * eye);
          off = eyeOffset(seen[eye].pupil, o0, o3);
          offX[eye].push_back(off.x()), offY[eye].push_back(off.y());
          mpOffX[eye].push_back(mpOff.x()), mpOffY[eye].push_back(mpOff.y());
        }
        if (dump.is_open()) {
          dump << index << ',' << (left ? "L" : "R") << ',' << seen[eye].found << ',' << seen[eye].pupil.x() << ','
               << seen[eye].pupil.y() << ',' << iris.x() << ',' << iris.y() << ',' << width << ',' << err << ','
               << off.x() << ',' << off.y() << ',' << mpOff.x() << ',' << mpOff.y() << ',' << ourMpOff.x() << ','
               << ourMpOff.y() << ',' << gaze[eye].yaw << ','
               << gaze[eye].pitch << ',' << seen[eye].contrast << ',' << seen[eye].opening;
        }
        if (!imageDir.empty() && index % 50 == 0) {
          const Eigen::Vector2d lo = landmarks.middleCols<6>(36 + 6 * eye).rowwise().minCoeff();
          const Eigen::Vector2d hi = landmarks.middleCols<6>(36 + 6 * eye).rowwise().maxCoeff();
          const int pad = static_cast<int>(width * 0.4);
          cv::Rect box(static_cast<int>(lo.x()) - pad, static_cast<int>(lo.y()) - pad,
                       static_cast<int>(hi.x() - lo.x()) + 2 * pad, static_cast<int>(hi.y() - lo.y()) + 2 * pad);
          box &= cv::Rect(0, 0, frame.cols, frame.rows);
          if (box.area() > 0) {
            const int s = 8;
            cv::Mat big;
            cv::resize(frame(box), big, {}, s, s, cv::INTER_NEAREST);
            auto at = [&](const Eigen::Vector2d& p) {
              return cv::Point(static_cast<int>((p.x() - box.x + 0.5) * s), static_cast<int>((p.y() - box.y + 0.5) * s));
            };
            for (int k = 0; k < 6; ++k) {
              cv::line(big, at(landmarks.col(36 + 6 * eye + k)), at(landmarks.col(36 + 6 * eye + (k + 1) % 6)), {0, 255, 255}, 1);
            }
            cv::circle(big, at(iris), 5, {0, 255, 0}, 2);  // MediaPipe: green
            if (seen[eye].found) cv::circle(big, at(seen[eye].pupil), 5, {0, 0, 255}, 2);  // ours: red
            cv::imwrite(imageDir + "/f" + std::to_string(index) + (left ? "_L" : "_R") + ".png", big);
          }
        }
        if (dump.is_open() && eye == 0) dump << '\n';
      }
      if (withRecord) {
        std::array<double, face::kArkitCount> arkit{};
        eyes::eyeLookWeights(gaze[1], gaze[0], arkit);
        const auto& names = face::arkitNames();
        for (int k = 0; k < 8; ++k) {
          const int at = static_cast<int>(std::find(names.begin(), names.end(), kLook[k]) - names.begin());
          ours[k].push_back(arkit[at]);
          theirs[k].push_back(m->second.scores.at(kLook[k]));
          theirsMirrored[k].push_back(m->second.scores.at(compare::mirrored(kLook[k])));
        }
        if (gaze[0].found || gaze[1].found) {
          const int n = int(gaze[0].found) + int(gaze[1].found);
          yawAll.push_back((gaze[0].yaw + gaze[1].yaw) / n);
          pitchAll.push_back((gaze[0].pitch + gaze[1].pitch) / n);
          const auto& s = m->second.scores;
          // MediaPipe's horizontal: towards the subject's left if its Left is the subject's left.
          mpYaw.push_back(0.5 * (s.at("eyeLookOutLeft") - s.at("eyeLookInLeft") + s.at("eyeLookInRight") -
                                 s.at("eyeLookOutRight")));
          mpPitch.push_back(0.5 * (s.at("eyeLookUpLeft") + s.at("eyeLookUpRight") - s.at("eyeLookDownLeft") -
                                   s.at("eyeLookDownRight")));
        }
      }
      if (dump.is_open()) {
        for (int k = 0; k < 8; ++k) {
          dump << ',' << (ours[k].empty() ? 0.0 : ours[k].back()) << ',' << m->second.scores.at(kLook[k]);
        }
        dump << '\n';
      }
    }
    std::printf("landmarks: %s; pupil locator %.1f us per eye (mean of %d calls, this run)\n",
                withRecord ? "tracker (record)" : "MediaPipe's", 1e6 * seconds / std::max(calls, 1), calls);
    const char* eyeName[2] = {"right (36-41)", "left (42-47)"};
    for (int eye = 0; eye < 2; ++eye) {
      std::printf("eye %-13s found %d/%d  error/eye width median %.1f%% p90 %.1f%%  offset corr x %.3f y %.3f\n",
                  eyeName[eye], found[eye], tried[eye], 100 * percentile(error[eye], 50), 100 * percentile(error[eye], 90),
                  correlation(offX[eye], mpOffX[eye]), correlation(offY[eye], mpOffY[eye]));
    }
    if (withRecord) {
      std::printf("gaze yaw vs MediaPipe (Out-In L + In-Out R)/2: corr %.3f; pitch vs (Up-Down): corr %.3f\n",
                  correlation(yawAll, mpYaw), correlation(pitchAll, mpPitch));
      for (int k = 0; k < 8; ++k) {
        std::printf("%-17s corr %6.3f (vs MediaPipe's %-17s %6.3f)  ours p5..p95 %.2f..%.2f  MP %.2f..%.2f\n", kLook[k],
                    correlation(ours[k], theirs[k]), compare::mirrored(kLook[k]).c_str(),
                    correlation(ours[k], theirsMirrored[k]), percentile(ours[k], 5), percentile(ours[k], 95),
                    percentile(theirs[k], 5), percentile(theirs[k], 95));
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "pupil_eval: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
