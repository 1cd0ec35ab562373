// The C API (include/dde/dde_c.h) over the C++ API (include/dde/tracker.h), and nothing
// else: every function catches whatever the C++ side throws and turns it into a status code
// and a thread-local message, so no exception crosses into C.
#include "dde/dde_c.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "dde/tracker.h"

static_assert(DDE_LANDMARK_COUNT == dde::kLandmarkCount);
static_assert(DDE_BLENDSHAPE_COUNT == dde::kBlendshapeCount);
static_assert(DDE_ERROR_INVALID_ARGUMENT == static_cast<int>(dde::Error::Code::InvalidArgument));
static_assert(DDE_ERROR_GRAPH == static_cast<int>(dde::Error::Code::Graph));
static_assert(DDE_ERROR_RUN == static_cast<int>(dde::Error::Code::Run));
static_assert(DDE_ERROR_CLOSED == static_cast<int>(dde::Error::Code::Closed));
static_assert(DDE_ERROR_USAGE == static_cast<int>(dde::Error::Code::Usage));

// The handles: plain wrappers, so that a C pointer is all a caller ever holds.
struct dde_tracker {
  explicit dde_tracker(const dde::TrackerOptions& options) : tracker(options) {}
  dde::Tracker tracker;
};
struct dde_frame {
  dde::TrackedFrame frame;
};
struct dde_calibration {
  dde::Calibration calibration;
};

namespace {

// The last failure's message on this thread. errorPointer is what dde_last_error() returns:
// the text, or a fixed sentence when even the text could not be stored.
thread_local std::string errorText;
thread_local const char* errorPointer = "";

// Records a failure (the message's parts joined) and returns CODE. Never throws.
int fail(int code, const char* a, const char* b = "", const char* c = "", const char* d = "") noexcept {
  try {
    // Built apart first: a part may point into errorText (a caller passing dde_last_error()).
    std::string text = std::string(a).append(b).append(c).append(d);
    errorText.swap(text);
    errorPointer = errorText.c_str();
  } catch (...) {
    errorPointer = "out of memory (while storing an error message)";
  }
  return code;
}

int nullArgument(const char* function, const char* argument) noexcept {
  return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": argument '", argument, "' is NULL");
}

// Runs BODY(FUNCTION), the body of the C function FUNCTION, which returns a status; turns
// every exception into a status and a message.
template <class Body>
int guarded(const char* function, Body&& body) noexcept {
  try {
    return body(function);
  } catch (const dde::Error& error) {
    return fail(static_cast<int>(error.code()), error.what());
  } catch (const std::bad_alloc&) {
    return fail(DDE_ERROR_INTERNAL, function, ": out of memory");
  } catch (const std::exception& error) {
    return fail(DDE_ERROR_INTERNAL, function, ": internal error: ", error.what());
  } catch (...) {
    return fail(DDE_ERROR_INTERNAL, function, ": internal error: an exception of an unknown type");
  }
}

// Inside a guarded body: a NULL pointer argument ends the call with a message naming it.
#define DDE_REQUIRE(argument) \
  if (!(argument)) return nullArgument(function, #argument)

// dde_tracker_create's and dde_run_graph's parameter list, checked, into OUT.
int readParams(const char* function, const char* const* params, int count, std::vector<std::string>& out) {
  if (count < 0)
    return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": param_count is ", std::to_string(count).c_str(),
                " (expected 0 or more)");
  if (count > 0 && !params)
    return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": argument 'params' is NULL but param_count is ",
                std::to_string(count).c_str());
  for (int i = 0; i < count; ++i) {
    if (!params[i]) return nullArgument(function, ("params[" + std::to_string(i) + "]").c_str());
    out.emplace_back(params[i]);
  }
  return DDE_OK;
}

// The face FACE of FRAME (not NULL), or a status when FACE is out of range.
int faceAt(const char* function, const dde_frame* frame, int face, const dde::Face*& out) {
  const auto count = frame->frame.faces.size();
  if (face < 0 || static_cast<std::size_t>(face) >= count)
    return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": face index ",
                (std::to_string(face) + " is out of range (the frame has " + std::to_string(count) +
                 (count == 1 ? " face)" : " faces)"))
                    .c_str());
  out = &frame->frame.faces[static_cast<std::size_t>(face)];
  return DDE_OK;
}

// The body of the dde_face_* accessors with one output: checks FRAME, OUTPUT (named
// OUTPUT_NAME) and the index FACE, then FILL(face) writes the output.
template <class Fill>
int withFace(const char* function, const dde_frame* frame, int face, const void* output, const char* outputName,
             Fill&& fill) noexcept {
  return guarded(function, [&](const char* function) -> int {
    DDE_REQUIRE(frame);
    if (!output) return nullArgument(function, outputName);
    const dde::Face* found = nullptr;
    if (const int status = faceAt(function, frame, face, found)) return status;
    return fill(*found);
  });
}

// The user USER of CALIBRATION, or a status when USER is out of range.
int findUser(const char* function, const dde_calibration* calibration, int user, const dde::UserCalibration*& out) {
  const auto count = calibration->calibration.users.size();
  if (user < 0 || static_cast<std::size_t>(user) >= count)
    return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": user index ",
                (std::to_string(user) + " is out of range (the calibration has " + std::to_string(count) +
                 (count == 1 ? " user)" : " users)"))
                    .c_str());
  out = &calibration->calibration.users[static_cast<std::size_t>(user)];
  return DDE_OK;
}

}  // namespace

extern "C" {

const char* dde_last_error(void) { return errorPointer; }

const char* dde_version(void) {
#ifdef DDE_VERSION
  return DDE_VERSION;  // the project's version, defined by api/CMakeLists.txt
#else
  return "unknown";    // built without DDE_VERSION: tests/api/c's test fails on it
#endif
}

// ---- Trackers ----

int dde_tracker_create(const char* graph, const char* const* params, int param_count, const char* video,
                       dde_tracker** out) {
  if (out) *out = nullptr;
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(out);
    dde::TrackerOptions options;
    if (graph) options.graph = graph;
    if (video) options.video = video;
    if (const int status = readParams(function, params, param_count, options.params)) return status;
    *out = new dde_tracker(options);
    return DDE_OK;
  });
}

int dde_tracker_track(dde_tracker* tracker, const uint8_t* pixels, int width, int height, int channels,
                      size_t stride, double seconds, dde_frame** out) {
  if (out) *out = nullptr;
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    DDE_REQUIRE(pixels);
    DDE_REQUIRE(out);
    const dde::ImageView image{pixels, width, height, channels, stride};
    *out = new dde_frame{tracker->tracker.track(image, seconds)};
    return DDE_OK;
  });
}

int dde_tracker_next(dde_tracker* tracker, dde_frame** out) {
  if (out) *out = nullptr;
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    DDE_REQUIRE(out);
    std::optional<dde::TrackedFrame> next = tracker->tracker.next();
    if (next) *out = new dde_frame{std::move(*next)};
    return DDE_OK;
  });
}

int dde_tracker_takes_frames(const dde_tracker* tracker, int* takes_frames) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    DDE_REQUIRE(takes_frames);
    *takes_frames = tracker->tracker.takesFrames() ? 1 : 0;
    return DDE_OK;
  });
}

int dde_tracker_frames_per_second(const dde_tracker* tracker, double* fps) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    DDE_REQUIRE(fps);
    *fps = tracker->tracker.framesPerSecond();
    return DDE_OK;
  });
}

int dde_tracker_close(dde_tracker* tracker) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    tracker->tracker.close();
    return DDE_OK;
  });
}

int dde_tracker_is_closed(const dde_tracker* tracker, int* closed) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    DDE_REQUIRE(closed);
    *closed = tracker->tracker.closed() ? 1 : 0;
    return DDE_OK;
  });
}

void dde_tracker_destroy(dde_tracker* tracker) {
  if (!tracker) return;
  // The destructor would close a running graph too; closing here first keeps a node's
  // failure on the way inside guarded (its status is dropped: dde_tracker_close reports it).
  guarded(__func__, [&](const char*) -> int {
    tracker->tracker.close();
    return DDE_OK;
  });
  delete tracker;
}

int dde_run_graph(const char* graph, const char* const* params, int param_count, int64_t* frames,
                  double* seconds, int* stopped) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(graph);
    DDE_REQUIRE(frames);
    DDE_REQUIRE(seconds);
    DDE_REQUIRE(stopped);
    std::vector<std::string> overrides;
    if (const int status = readParams(function, params, param_count, overrides)) return status;
    const dde::RunSummary summary = dde::runGraph(graph, overrides);
    *frames = summary.frames;
    *seconds = summary.seconds;
    *stopped = summary.stopped ? 1 : 0;
    return DDE_OK;
  });
}

// ---- One frame's result ----

int dde_frame_index(const dde_frame* frame, int64_t* index) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(frame);
    DDE_REQUIRE(index);
    *index = frame->frame.index;
    return DDE_OK;
  });
}

int dde_frame_seconds(const dde_frame* frame, double* seconds) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(frame);
    DDE_REQUIRE(seconds);
    *seconds = frame->frame.seconds;
    return DDE_OK;
  });
}

int dde_frame_face_count(const dde_frame* frame, int* count) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(frame);
    DDE_REQUIRE(count);
    *count = static_cast<int>(frame->frame.faces.size());
    return DDE_OK;
  });
}

void dde_frame_free(dde_frame* frame) { delete frame; }

int dde_face_id(const dde_frame* frame, int face, int* id) {
  return withFace(__func__, frame, face, id, "id", [&](const dde::Face& found) -> int {
    *id = found.id;
    return DDE_OK;
  });
}

int dde_face_user(const dde_frame* frame, int face, uint64_t* user) {
  return withFace(__func__, frame, face, user, "user", [&](const dde::Face& found) -> int {
    *user = found.user;
    return DDE_OK;
  });
}

int dde_face_landmarks(const dde_frame* frame, int face, float* xy) {
  return withFace(__func__, frame, face, xy, "xy", [&](const dde::Face& found) -> int {
    for (std::size_t i = 0; i < found.landmarks.size(); ++i) {
      xy[2 * i] = found.landmarks[i].x;
      xy[2 * i + 1] = found.landmarks[i].y;
    }
    return DDE_OK;
  });
}

int dde_face_rotation(const dde_frame* frame, int face, double* wxyz) {
  return withFace(__func__, frame, face, wxyz, "wxyz", [&](const dde::Face& found) -> int {
    std::memcpy(wxyz, found.rotation.data(), sizeof found.rotation);
    return DDE_OK;
  });
}

int dde_face_translation(const dde_frame* frame, int face, double* xyz) {
  return withFace(__func__, frame, face, xyz, "xyz", [&](const dde::Face& found) -> int {
    std::memcpy(xyz, found.translation.data(), sizeof found.translation);
    return DDE_OK;
  });
}

int dde_face_focal(const dde_frame* frame, int face, double* focal) {
  return withFace(__func__, frame, face, focal, "focal", [&](const dde::Face& found) -> int {
    *focal = found.focal;
    return DDE_OK;
  });
}

int dde_face_blendshapes(const dde_frame* frame, int face, float* weights) {
  return withFace(__func__, frame, face, weights, "weights", [&](const dde::Face& found) -> int {
    std::memcpy(weights, found.blendshapes.data(), sizeof found.blendshapes);
    return DDE_OK;
  });
}

int dde_face_blendshape(const dde_frame* frame, int face, const char* name, float* weight) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(frame);
    DDE_REQUIRE(name);
    DDE_REQUIRE(weight);
    const dde::Face* found = nullptr;
    if (const int status = faceAt(function, frame, face, found)) return status;
    const int index = dde::blendshapeIndex(name);
    if (index < 0)
      return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": unknown blendshape name '", name,
                  "' (expected one of the 52 ARKit names that dde_blendshape_name gives, such as jawOpen)");
    *weight = found->blendshapes[static_cast<std::size_t>(index)];
    return DDE_OK;
  });
}

int dde_face_confidence(const dde_frame* frame, int face, double* confidence) {
  return withFace(__func__, frame, face, confidence, "confidence", [&](const dde::Face& found) -> int {
    *confidence = found.confidence;
    return DDE_OK;
  });
}

int dde_face_keyframe(const dde_frame* frame, int face, int* keyframe) {
  return withFace(__func__, frame, face, keyframe, "keyframe", [&](const dde::Face& found) -> int {
    *keyframe = found.keyframe ? 1 : 0;
    return DDE_OK;
  });
}

int dde_face_eye(const dde_frame* frame, int face, int eye, int* found, float* pupil_xy, double* yaw,
                 double* pitch, double* opening) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(frame);
    DDE_REQUIRE(found);
    DDE_REQUIRE(pupil_xy);
    DDE_REQUIRE(yaw);
    DDE_REQUIRE(pitch);
    DDE_REQUIRE(opening);
    if (eye != DDE_EYE_LEFT && eye != DDE_EYE_RIGHT)
      return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": eye is ", std::to_string(eye).c_str(),
                  " (expected DDE_EYE_LEFT, 0, or DDE_EYE_RIGHT, 1)");
    const dde::Face* tracked = nullptr;
    if (const int status = faceAt(function, frame, face, tracked)) return status;
    const dde::Eye& which = eye == DDE_EYE_LEFT ? tracked->leftEye : tracked->rightEye;
    *found = which.found ? 1 : 0;
    pupil_xy[0] = which.pupil.x;
    pupil_xy[1] = which.pupil.y;
    *yaw = which.yaw;
    *pitch = which.pitch;
    *opening = which.opening ? *which.opening : std::numeric_limits<double>::quiet_NaN();
    return DDE_OK;
  });
}

// ---- Blendshape names ----

int dde_blendshape_count(void) { return dde::kBlendshapeCount; }

const char* dde_blendshape_name(int index) {
  if (index < 0 || index >= dde::kBlendshapeCount) {
    char number[16];
    std::snprintf(number, sizeof number, "%d", index);
    fail(DDE_ERROR_INVALID_ARGUMENT, "dde_blendshape_name: index ", number, " is outside 0 to 51");
    return nullptr;
  }
  // blendshapeNames() is a function-local static: the names live as long as the library.
  return dde::blendshapeNames()[static_cast<std::size_t>(index)].c_str();
}

int dde_blendshape_index(const char* name) {
  if (!name) return -1;
  try {
    return dde::blendshapeIndex(name);
  } catch (...) {  // documented not to throw, but nothing may cross into C
    return -1;
  }
}

// ---- Calibration ----

int dde_tracker_calibration(const dde_tracker* tracker, dde_calibration** out) {
  if (out) *out = nullptr;
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(tracker);
    DDE_REQUIRE(out);
    *out = new dde_calibration{tracker->tracker.calibration()};
    return DDE_OK;
  });
}

int dde_calibration_focal(const dde_calibration* calibration, double* focal, int* steps) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(calibration);
    DDE_REQUIRE(focal);
    DDE_REQUIRE(steps);
    *focal = calibration->calibration.focal;
    *steps = calibration->calibration.focalSteps;
    return DDE_OK;
  });
}

int dde_calibration_user_count(const dde_calibration* calibration, int* count) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(calibration);
    DDE_REQUIRE(count);
    *count = static_cast<int>(calibration->calibration.users.size());
    return DDE_OK;
  });
}

int dde_calibration_user(const dde_calibration* calibration, int user, int* track, uint64_t* id, int* steps,
                         int* keyframes) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(calibration);
    DDE_REQUIRE(track);
    DDE_REQUIRE(id);
    DDE_REQUIRE(steps);
    DDE_REQUIRE(keyframes);
    const dde::UserCalibration* found = nullptr;
    if (const int status = findUser(function, calibration, user, found)) return status;
    *track = found->track;
    *id = found->user;
    *steps = found->steps;
    *keyframes = found->keyframes;
    return DDE_OK;
  });
}

int dde_calibration_identity(const dde_calibration* calibration, int user, double* buffer, size_t capacity,
                             size_t* count) {
  return guarded(__func__, [&](const char* function) -> int {
    DDE_REQUIRE(calibration);
    DDE_REQUIRE(count);
    if (capacity > 0 && !buffer)
      return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": argument 'buffer' is NULL but capacity is ",
                  std::to_string(capacity).c_str());
    const dde::UserCalibration* found = nullptr;
    if (const int status = findUser(function, calibration, user, found)) return status;
    const std::size_t size = found->identity.size();
    *count = size;
    if (capacity == 0) return DDE_OK;
    if (capacity < size)
      return fail(DDE_ERROR_INVALID_ARGUMENT, function, ": buffer holds ",
                  (std::to_string(capacity) + " values, the identity has " + std::to_string(size)).c_str());
    if (size > 0) std::memcpy(buffer, found->identity.data(), size * sizeof(double));
    return DDE_OK;
  });
}

void dde_calibration_free(dde_calibration* calibration) { delete calibration; }

}  // extern "C"
