// Output nodes for avatars and animation tools.
//
//   VmcSender    streams the face to a VMC receiver (VSeeFace, VNyan, ...) over OSC/UDP (vmc.h).
//   CsvRecorder  writes a Live Link Face CSV take, one row per frame with a face (live_link_csv.h).
#include <spdlog/spdlog.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include "framework/node.h"
#include "nodes/output/live_link_csv.h"
#include "nodes/output/select_face.h"
#include "nodes/output/vmc.h"
#include "nodes/recording/line_file.h"
#include "nodes/types/finite_face.h"

namespace dde::output {
namespace {

// One bundle per sent frame (see vmc.h). Frames without the chosen face send nothing. A send
// that fails (no network, a full socket buffer) is a counted warning: the first one is
// logged, then a count at close; sending never stops the graph. A UDP send returns once
// the datagram is in the kernel's buffer (about 17 µs a frame, output_bench), so the node
// can stay on the main path; `async: true` takes even that off it. A value that could not be
// read on a frame (NaN, an infinity) is sent as its last finite value or the neutral one
// (nodes/types/finite_face.h), counted in a warning at close.
//   YAML: - {name: vmc, type: VmcSender, params: {host: 127.0.0.1, port: 39539}}
class VmcSenderNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("streams blendshapes, head pose and eye bones to a VMC receiver (VSeeFace, VNyan) over OSC/UDP")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces of each frame")
        .param<std::string>("host", "127.0.0.1", "the receiver's host name or address")
        .param<std::int64_t>("port", 39539, "the receiver's UDP port (39539: the VMC default)")
        .range(1, 65535)
        .param<std::int64_t>("face", -1, "the track id to send; -1: the first face of each frame")
        .range(-1, std::nullopt)
        .param<std::int64_t>("send_every", 1, "send every Nth frame that has the face (1: all)")
        .range(1, std::nullopt)
        .param<bool>("mirror", false, "move the avatar like a mirror image (swap left and right)");
  }
  void open(const NodeParams& params) override {
    const std::string host = params.get<std::string>("host");
    const std::int64_t port = params.get<std::int64_t>("port");
    if (host.empty()) throw std::invalid_argument("host is empty");
    face_ = params.get<std::int64_t>("face");
    sendEvery_ = params.get<std::int64_t>("send_every");
    mirror_ = params.get<bool>("mirror");
    target_ = host + ":" + std::to_string(port);
    client_ = std::make_unique<VmcClient>(host, static_cast<int>(port));
  }
  void process(ProcessContext& ctx) override {
    tracking::FaceTracks tracks = ctx.get<tracking::FaceTracks>("TRACKS");
    finite_.apply(tracks);
    const tracking::FaceTrack* face = selectFace(tracks, face_);
    if (!face || framesWithFace_++ % sendEvery_ != 0) return;
    if (!origin_) origin_ = face->translation;
    if (!client_->send(face->blendshapes, toVmcHead(*face, *origin_), face->confidence, mirror_, toVmcEyes(*face)) &&
        client_->failed() == 1)
      spdlog::warn("VmcSender: cannot send to {}: {} (further failures are counted)", target_, client_->lastError());
  }
  void close() override {
    if (client_ && client_->failed() > 0)
      spdlog::warn("VmcSender: {} of {} frames could not be sent to {}", client_->failed(),
                   client_->failed() + client_->sent(), target_);
    client_.reset();
    if (finite_.facesHeld() > 0)
      spdlog::warn("VmcSender: {} faces had values that could not be read, sent as held ({})", finite_.facesHeld(),
                   finite_.heldSummary());
  }

 private:
  tracking::FiniteFaces finite_;
  std::int64_t face_ = -1, sendEvery_ = 1, framesWithFace_ = 0;
  bool mirror_ = false;
  std::string target_;
  std::optional<Eigen::Vector3d> origin_;
  std::unique_ptr<VmcClient> client_;
};
DDE_NODE(VmcSender, VmcSenderNode);

// Writes the header at open and each row with one write(2) as soon as its frame arrives, so
// a crash loses at most the frame in hand. Frames without the chosen face get no row (a take
// has no gaps marker; the timecodes show them). A failed write (disk full) stops the run with
// a message; the rows written before stay a valid CSV. A value that could not be read on a
// frame is written as its last finite value or the neutral one (finite_face.h), counted in a
// warning at close: the layout has no place to say so per row.
//   YAML: - {name: csv, type: CsvRecorder, params: {path: out/take.csv}}
class CsvRecorderNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("writes a Live Link Face CSV take: one row per frame with a tracked face")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces of each frame")
        .requiredParam<std::string>("path", "the .csv file to write (its folder is created; an existing file is replaced)")
        .param<std::int64_t>("fps", 30, "the timecode's frame rate (an integer, as in Live Link Face)")
        .range(1, 1000)
        .param<std::int64_t>("face", -1, "the track id to record; -1: the first face of each frame")
        .range(-1, std::nullopt);
  }
  void open(const NodeParams& params) override {
    path_ = params.get<std::string>("path");
    fps_ = params.get<std::int64_t>("fps");
    face_ = params.get<std::int64_t>("face");
    file_ = std::make_unique<recording::LineFile>(path_, "CSV", "rows", /*headerLines=*/1);
    file_->append(liveLinkHeader());
  }
  void process(ProcessContext& ctx) override {
    tracking::FaceTracks tracks = ctx.get<tracking::FaceTracks>("TRACKS");
    finite_.apply(tracks);
    const tracking::FaceTrack* face = selectFace(tracks, face_);
    if (!face) return;
    file_->append(liveLinkRow(*face, tracks.seconds, static_cast<int>(fps_)));
  }
  void close() override {
    file_.reset();
    if (finite_.facesHeld() > 0)
      spdlog::warn("CsvRecorder: {} faces had values that could not be read, written as held in {} ({})",
                   finite_.facesHeld(), path_, finite_.heldSummary());
  }

 private:
  tracking::FiniteFaces finite_;
  std::string path_;
  std::int64_t fps_ = 30, face_ = -1;
  std::unique_ptr<recording::LineFile> file_;
};
DDE_NODE(CsvRecorder, CsvRecorderNode);

}  // namespace
}  // namespace dde::output
