// dde._dde: the Python bindings of the embedding API (include/dde/tracker.h, nothing internal)
// and read_video(), which decodes a video into NumPy frames exactly as the VideoFile node does.
// The package dde (dde/__init__.py) re-exports everything here; its docs are in dde/__init__.pyi.
//
// Frames are read in place (an ImageView over the array's buffer, no copy); results are
// converted into plain Python objects once, after the call. The GIL is released while the
// tracker works, so other Python threads run; a per-Tracker mutex keeps two Python threads
// from calling into the same Tracker at once, which the C++ API does not allow.
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "dde/tracker.h"

namespace py = pybind11;

namespace {

static_assert(sizeof(dde::Point) == 2 * sizeof(float), "landmarks are copied as a 68x2 float block");

// The exception classes (created in PYBIND11_MODULE, alive as long as the module).
struct ErrorClasses {
  PyObject* base = nullptr;
  PyObject* invalidArgument = nullptr;
  PyObject* graph = nullptr;
  PyObject* run = nullptr;
  PyObject* closed = nullptr;
  PyObject* usage = nullptr;

  PyObject* of(dde::Error::Code code) const {
    switch (code) {
      case dde::Error::Code::InvalidArgument: return invalidArgument;
      case dde::Error::Code::Graph: return graph;
      case dde::Error::Code::Run: return run;
      case dde::Error::Code::Closed: return closed;
      case dde::Error::Code::Usage: return usage;
    }
    return base;
  }
};
ErrorClasses errors;

// Raises CLS(message) with its `code` attribute set (the C API's error code).
void raiseError(PyObject* cls, const char* message, int code) {
  PyObject* instance = PyObject_CallFunction(cls, "s", message);
  if (!instance) return;  // the call's own error stays set
  PyObject* codeValue = PyLong_FromLong(code);
  if (codeValue) PyObject_SetAttrString(instance, "code", codeValue);
  Py_XDECREF(codeValue);
  PyErr_SetObject(cls, instance);
  Py_DECREF(instance);
}

[[noreturn]] void invalidArgument(const std::string& message) {
  throw dde::Error(dde::Error::Code::InvalidArgument, message);
}

// The blendshape names as Python strings, made once (every frame's dict reuses them).
py::tuple& blendshapeNameTuple() {
  static py::tuple* names = [] {
    auto* tuple = new py::tuple(dde::kBlendshapeCount);  // kept to the end of the process
    for (int i = 0; i < dde::kBlendshapeCount; ++i)
      (*tuple)[i] = py::str(dde::blendshapeNames()[static_cast<std::size_t>(i)]);
    return tuple;
  }();
  return *names;
}

std::string typeName(py::handle object) { return py::str(py::type::handle_of(object).attr("__name__")); }

// A path argument: str or os.PathLike (None: empty).
std::string pathArgument(const py::object& value, const char* what) {
  if (value.is_none()) return {};
  if (!py::isinstance<py::str>(value) && !py::hasattr(value, "__fspath__"))
    throw py::type_error(std::string(what) + ": expected a str or os.PathLike, got " + typeName(value));
  return py::str(py::module_::import("os").attr("fsdecode")(value));
}

// One keyword argument as a `--set` override: "node__param" or "node.param" or a graph key,
// the value a bool ("true"/"false"), an integer, a float (repr: round-trips) or a str.
std::string overrideOf(const std::string& key, py::handle value) {
  std::string name;
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (key[i] == '_' && i + 1 < key.size() && key[i + 1] == '_') {
      name += '.';
      ++i;
    } else {
      name += key[i];
    }
  }
  std::string text;
  if (PyBool_Check(value.ptr())) {
    text = value.ptr() == Py_True ? "true" : "false";
  } else if (py::isinstance<py::str>(value)) {
    text = value.cast<std::string>();
  } else if (PyFloat_Check(value.ptr())) {
    text = py::repr(value);
  } else if (PyIndex_Check(value.ptr())) {  // int, numpy integers
    text = py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())));
  } else if (py::hasattr(value, "__float__") && !py::isinstance<py::bytes>(value)) {  // numpy floats
    text = py::repr(py::float_(py::reinterpret_borrow<py::object>(value)));
  } else {
    throw py::type_error("parameter " + key + ": expected a bool, int, float or str, got " + typeName(value));
  }
  return name + "=" + text;
}

std::vector<std::string> overridesOf(const py::dict& params) {
  std::vector<std::string> out;
  for (auto [key, value] : params) {
    if (!py::isinstance<py::str>(key)) throw py::type_error("parameter names must be str");
    out.push_back(overrideOf(key.cast<std::string>(), value));
  }
  return out;
}

// The pixels of FRAME as an ImageView, without a copy. FRAME must be a uint8 ndarray of
// shape (H, W) gray, (H, W, 1), (H, W, 3) BGR or (H, W, 4) BGRA whose pixels lie contiguous
// within each row; rows may be any positive stride apart (a crop frame[y0:y1, x0:x1] is fine).
dde::ImageView viewOf(py::handle frame) {
  if (!py::isinstance<py::array>(frame))
    throw py::type_error("frame: expected a numpy.ndarray of uint8 (HxWx3 BGR, HxWx4 BGRA or HxW gray), got " +
                         typeName(frame));
  const auto array = py::reinterpret_borrow<py::array>(frame);
  const py::dtype dtype = array.dtype();
  if (dtype.kind() != 'u' || dtype.itemsize() != 1)
    throw py::type_error("frame: expected dtype uint8, got " + py::str(static_cast<const py::handle&>(dtype)).cast<std::string>() +
                         " (convert with frame.astype(numpy.uint8) after scaling to 0-255)");
  const auto ndim = array.ndim();
  if (ndim != 2 && ndim != 3)
    invalidArgument("frame: expected an HxW (gray) or HxWxC array, got a " + std::to_string(ndim) + "-D array");
  const py::ssize_t height = array.shape(0), width = array.shape(1);
  const py::ssize_t channels = ndim == 3 ? array.shape(2) : 1;
  if (channels != 1 && channels != 3 && channels != 4)
    invalidArgument("frame: expected 1 (gray), 3 (BGR) or 4 (BGRA) channels, got an HxWx" +
                    std::to_string(channels) + " array");
  if (height == 0 || width == 0)
    invalidArgument("frame: expected at least one pixel, got an empty " + std::to_string(height) + "x" +
                    std::to_string(width) + " frame");
  if (height > INT_MAX || width > INT_MAX) invalidArgument("frame: larger than 2^31 pixels a side");
  // Each row's pixels must be one contiguous run of width * channels bytes (a stride along an
  // axis of length 1 does not matter).
  const bool channelsPacked = channels == 1 || ndim == 2 || array.strides(2) == 1;
  const bool pixelsPacked = width == 1 || array.strides(1) == channels;
  const py::ssize_t rowBytes = width * channels;
  const bool rowsForward = height == 1 || array.strides(0) >= rowBytes;
  if (!channelsPacked || !pixelsPacked || !rowsForward)
    invalidArgument("frame: expected each row's pixels contiguous (strides (row, " + std::to_string(channels) +
                    ", 1) with row >= " + std::to_string(rowBytes) + "), got strides (" +
                    std::to_string(array.strides(0)) + ", " + std::to_string(array.strides(1)) +
                    (ndim == 3 ? ", " + std::to_string(array.strides(2)) : std::string()) +
                    "); pass numpy.ascontiguousarray(frame)");
  dde::ImageView view;
  view.data = static_cast<const std::uint8_t*>(array.data());
  view.width = static_cast<int>(width);
  view.height = static_cast<int>(height);
  view.channels = static_cast<int>(channels);
  view.stride = height == 1 ? static_cast<std::size_t>(rowBytes) : static_cast<std::size_t>(array.strides(0));
  return view;
}

template <class T, std::size_t N>
py::array_t<T> arrayOf(const std::array<T, N>& values) {
  py::array_t<T> out(static_cast<py::ssize_t>(N));
  std::memcpy(out.mutable_data(), values.data(), sizeof(T) * N);
  return out;
}

// The Python side of the results: plain values made once per frame.
struct PyEye {
  bool found = false;
  py::array_t<float> pupil;
  double yaw = 0, pitch = 0;
  std::optional<double> opening;
};

struct PyFace {
  int id = 0;
  std::uint64_t user = 0;
  py::array_t<float> landmarks;
  py::array_t<double> rotation, translation;
  double focal = 0;
  py::dict blendshapes;
  py::array_t<float> blendshapeWeights;
  double confidence = 0;
  PyEye leftEye, rightEye;
  bool keyframe = false;
};

struct PyFrame {
  std::int64_t index = 0;
  double seconds = 0;
  py::list faces;
};

PyEye eyeOf(const dde::Eye& eye) {
  PyEye out;
  out.found = eye.found;
  out.pupil = arrayOf(std::array<float, 2>{eye.pupil.x, eye.pupil.y});
  out.yaw = eye.yaw;
  out.pitch = eye.pitch;
  out.opening = eye.opening;
  return out;
}

PyFace faceOf(const dde::Face& face) {
  PyFace out;
  out.id = face.id;
  out.user = face.user;
  out.landmarks = py::array_t<float>({py::ssize_t{dde::kLandmarkCount}, py::ssize_t{2}});
  std::memcpy(out.landmarks.mutable_data(), face.landmarks.data(), sizeof(face.landmarks));
  out.rotation = arrayOf(face.rotation);
  out.translation = arrayOf(face.translation);
  out.focal = face.focal;
  const py::tuple& names = blendshapeNameTuple();
  for (int i = 0; i < dde::kBlendshapeCount; ++i) out.blendshapes[names[i]] = face.blendshapes[static_cast<std::size_t>(i)];
  out.blendshapeWeights = arrayOf(face.blendshapes);
  out.confidence = face.confidence;
  out.leftEye = eyeOf(face.leftEye);
  out.rightEye = eyeOf(face.rightEye);
  out.keyframe = face.keyframe;
  return out;
}

py::object frameOf(const dde::TrackedFrame& frame) {
  PyFrame out;
  out.index = frame.index;
  out.seconds = frame.seconds;
  for (const dde::Face& face : frame.faces) out.faces.append(py::cast(faceOf(face)));
  return py::cast(std::move(out));
}

// A Tracker and the mutex that serialises the Python threads calling it.
class PyTracker {
 public:
  PyTracker(dde::TrackerOptions options) : graph_(options.graph), video_(options.video) {
    py::gil_scoped_release unlocked;  // models load here
    tracker_ = std::make_unique<dde::Tracker>(options);
  }
  // Runs CALL on the tracker without the GIL, one Python thread at a time.
  template <class Call>
  auto locked(Call&& call) {
    py::gil_scoped_release unlocked;
    std::lock_guard lock(mutex_);
    return call(*tracker_);
  }
  const std::string& graph() const { return graph_; }
  const std::string& video() const { return video_; }

 private:
  std::string graph_, video_;
  std::mutex mutex_;
  std::unique_ptr<dde::Tracker> tracker_;  // closed by its destructor, with the GIL held (it never calls Python)
};

// read_video(): the frames and times a VideoFile node with the same path, max_frames and
// max_width emits (nodes/capture/capture_nodes.cpp), as (HxWx3 uint8 BGR array, seconds).
class VideoReader {
 public:
  VideoReader(const std::string& path, std::int64_t maxFrames, int maxWidth)
      : path_(path), maxFrames_(maxFrames), maxWidth_(maxWidth) {
    if (maxFrames < 0) invalidArgument("read_video: max_frames must be >= 0 (0: no limit), got " + std::to_string(maxFrames));
    if (maxWidth < 0) invalidArgument("read_video: max_width must be >= 0 (0: keep the size), got " + std::to_string(maxWidth));
    if (!std::filesystem::is_regular_file(path)) {
      PyErr_SetString(PyExc_FileNotFoundError, ("video file " + path + " does not exist").c_str());
      throw py::error_already_set();
    }
    bool opened = false;
    {
      py::gil_scoped_release unlocked;
      opened = video_.open(path, cv::CAP_FFMPEG) && video_.isOpened();
    }
    if (!opened) invalidArgument("video file " + path + " cannot be decoded (not a video, or a codec FFmpeg lacks)");
    const double fps = video_.get(cv::CAP_PROP_FPS);
    frameSeconds_ = fps > 0 && fps < 1000 ? 1.0 / fps : 1.0 / 30;  // as VideoFile: 30 fps when the file says nothing
    frameCount_ = static_cast<std::int64_t>(video_.get(cv::CAP_PROP_FRAME_COUNT));
  }

  // The next (frame, seconds), or nothing at the end.
  std::optional<std::pair<py::array, double>> next() {
    auto image = std::make_unique<cv::Mat>();
    double seconds = 0;
    std::vector<std::int64_t> skipped;
    {
      py::gil_scoped_release unlocked;
      std::lock_guard lock(mutex_);
      if (!video_.isOpened() || (maxFrames_ > 0 && emitted_ >= maxFrames_) || !readFrame(*image, skipped)) {
        video_.release();
        image.reset();
      } else {
        if (maxWidth_ > 0 && image->cols > maxWidth_) {
          cv::Mat scaled;
          const double scale = double(maxWidth_) / image->cols;
          cv::resize(*image, scaled, {}, scale, scale, cv::INTER_AREA);
          *image = scaled;
        }
        if (!image->isContinuous()) *image = image->clone();
        ++emitted_;
        seconds = position_ * frameSeconds_;
      }
    }
    for (std::int64_t position : skipped)
      if (PyErr_WarnFormat(PyExc_RuntimeWarning, 1, "video file %s: frame %lld does not decode, skipping it",
                           path_.c_str(), static_cast<long long>(position)) < 0)
        throw py::error_already_set();
    if (!image) return std::nullopt;
    // The array views the decoded cv::Mat, which the capsule frees with the array.
    const py::ssize_t rows = image->rows, cols = image->cols, step = static_cast<py::ssize_t>(image->step[0]);
    if (image->type() != CV_8UC3) invalidArgument("video file " + path_ + ": decoded frames are not 8-bit BGR");
    std::uint8_t* data = image->data;
    py::capsule owner(image.release(), [](void* mat) { delete static_cast<cv::Mat*>(mat); });
    py::array frame(py::dtype::of<std::uint8_t>(), {rows, cols, py::ssize_t{3}}, {step, py::ssize_t{3}, py::ssize_t{1}}, data, owner);
    return std::pair{std::move(frame), seconds};
  }

  void close() {
    py::gil_scoped_release unlocked;
    std::lock_guard lock(mutex_);
    video_.release();
  }
  double fps() const { return 1.0 / frameSeconds_; }
  std::int64_t frameCount() const { return frameCount_; }
  const std::string& path() const { return path_; }

 private:
  // As VideoFileNode::readFrame: a corrupt frame in the middle is skipped, up to 50 in a row.
  bool readFrame(cv::Mat& image, std::vector<std::int64_t>& skipped) {
    for (int attempt = 0; attempt < kCorruptFramesTolerated; ++attempt) {
      ++position_;
      if (video_.read(image) && !image.empty()) return true;
      if (frameCount_ <= 0 || position_ >= frameCount_ - 1) return false;
      skipped.push_back(position_);
    }
    return false;
  }
  static constexpr int kCorruptFramesTolerated = 50;

  std::string path_;
  std::int64_t maxFrames_ = 0, emitted_ = 0, frameCount_ = 0, position_ = -1;
  int maxWidth_ = 0;
  double frameSeconds_ = 1.0 / 30;
  std::mutex mutex_;
  cv::VideoCapture video_;
};

std::string reprOf(double value) { return py::repr(py::float_(value)); }

}  // namespace

PYBIND11_MODULE(_dde, m) {
  // Signatures are written out in each docstring (and in dde/__init__.pyi), in Python's terms.
  py::options options;
  options.disable_function_signatures();
  m.doc() = "The bindings behind the package dde (use `import dde`).";

  // dde.Error and one subclass per dde::Error::Code; InvalidArgumentError is also a ValueError.
  // The classes live as long as the module, which holds them (and `errors` points at them).
  auto make = [&](const char* name, py::object bases, const char* doc) {
    PyObject* cls = PyErr_NewExceptionWithDoc((std::string("dde.") + name).c_str(), doc, bases.ptr(), nullptr);
    if (!cls) throw py::error_already_set();
    m.add_object(name, py::reinterpret_steal<py::object>(cls));
    return cls;
  };
  errors.base = make("Error", py::reinterpret_borrow<py::object>(PyExc_Exception),
                     "What went wrong in the tracker: a message naming the file, node, key or argument and what was "
                     "expected. `code` is the C API's error code (1-5).");
  const py::handle base(errors.base), valueError(PyExc_ValueError);
  errors.invalidArgument = make("InvalidArgumentError", py::make_tuple(base, valueError),
                                "A bad image, time, option or name (code 1). Also a ValueError.");
  errors.graph = make("GraphError", py::make_tuple(base),
                      "The graph file cannot be read or is not valid; the message lists every mistake (code 2).");
  errors.run = make("RunError", py::make_tuple(base),
                    "A node failed while opening or running; the tracker is closed (code 3).");
  errors.closed = make("ClosedError", py::make_tuple(base), "The tracker was closed (code 4).");
  errors.usage = make("UsageError", py::make_tuple(base),
                      "track() on a graph without an AppSource, or iterating one that has it (code 5).");
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const dde::Error& error) {
      raiseError(errors.of(error.code()), error.what(), static_cast<int>(error.code()));
    }
  });

  m.attr("LANDMARK_COUNT") = dde::kLandmarkCount;
  m.attr("BLENDSHAPE_COUNT") = dde::kBlendshapeCount;
  m.attr("BLENDSHAPE_NAMES") = blendshapeNameTuple();
  m.def("blendshape_index", [](const std::string& name) { return dde::blendshapeIndex(name); }, py::arg("name"),
        "blendshape_index(name: str) -> int\n\n"
        "The index of the blendshape NAME in BLENDSHAPE_NAMES (and in Face.blendshape_weights), or -1.");

  py::class_<PyEye>(m, "Eye", "One eye of a face: gaze from the pupil, blink from the lids.")
      .def_readonly("found", &PyEye::found, "False when no pupil was located (a closed eye, a face too small).")
      .def_readonly("pupil", &PyEye::pupil, "The pupil (x, y) in image pixels, a float32 array of 2.")
      .def_readonly("yaw", &PyEye::yaw, "Radians in the head's frame, > 0 towards the subject's left.")
      .def_readonly("pitch", &PyEye::pitch, "Radians in the head's frame, > 0 up.")
      .def_readonly("opening", &PyEye::opening,
                    "Lid distance over corner distance (~0.3 open, ~0.05 shut), or None when unknown.")
      .def("__repr__", [](const PyEye& eye) {
        return "Eye(found=" + std::string(eye.found ? "True" : "False") + ", yaw=" + reprOf(eye.yaw) +
               ", pitch=" + reprOf(eye.pitch) + ", opening=" + (eye.opening ? reprOf(*eye.opening) : "None") + ")";
      });

  py::class_<PyFace>(m, "Face", "One tracked face on one frame.")
      .def_readonly("id", &PyFace::id, "Stable while the same person stays tracked.")
      .def_readonly("user", &PyFace::user, "Whose identity: changes when a new user is detected.")
      .def_readonly("landmarks", &PyFace::landmarks, "The 68 iBUG landmarks (0-based), a 68x2 float32 array of image pixels.")
      .def_readonly("rotation", &PyFace::rotation, "Unit quaternion (w, x, y, z), model to OpenCV camera space, float64.")
      .def_readonly("translation", &PyFace::translation, "(x, y, z) in centimetres, camera space, float64.")
      .def_readonly("focal", &PyFace::focal, "The camera's focal length in pixels.")
      .def_readonly("blendshapes", &PyFace::blendshapes, "The 52 ARKit weights in [0, 1], a dict name -> float.")
      .def_readonly("blendshape_weights", &PyFace::blendshapeWeights,
                    "The same weights as a float32 array of 52, in BLENDSHAPE_NAMES order.")
      .def_readonly("confidence", &PyFace::confidence, "P(face) of the tracked crop, in [0, 1].")
      .def_readonly("left_eye", &PyFace::leftEye, "The subject's left eye (landmarks 42-47).")
      .def_readonly("right_eye", &PyFace::rightEye, "The subject's right eye (landmarks 36-41).")
      .def_readonly("keyframe", &PyFace::keyframe, "Chosen as a representative frame for adaptation.")
      .def("__repr__", [](const PyFace& face) {
        return "Face(id=" + std::to_string(face.id) + ", user=" + std::to_string(face.user) +
               ", confidence=" + reprOf(face.confidence) + ", focal=" + reprOf(face.focal) + ")";
      });

  py::class_<PyFrame>(m, "TrackedFrame", "The result of one frame.")
      .def_readonly("index", &PyFrame::index, "0, 1, 2, ... in the order the frames entered.")
      .def_readonly("seconds", &PyFrame::seconds, "The frame's time.")
      .def_readonly("faces", &PyFrame::faces, "A list of Face; empty when no face is tracked.")
      .def("__repr__", [](const PyFrame& frame) {
        return "TrackedFrame(index=" + std::to_string(frame.index) + ", seconds=" + reprOf(frame.seconds) +
               ", faces=" + std::to_string(py::len(frame.faces)) + ")";
      });

  py::class_<dde::UserCalibration>(m, "UserCalibration", "What adaptation learnt about one user.")
      .def_readonly("track", &dde::UserCalibration::track, "The Face.id it belongs to.")
      .def_readonly("user", &dde::UserCalibration::user, "The Face.user it belongs to.")
      .def_property_readonly(
          "identity",
          [](const dde::UserCalibration& user) {
            py::array_t<double> out(static_cast<py::ssize_t>(user.identity.size()));
            if (!user.identity.empty())
              std::memcpy(out.mutable_data(), user.identity.data(), user.identity.size() * sizeof(double));
            return out;
          },
          "The face model's identity coefficients, a float64 array (a new copy on each access).")
      .def_readonly("steps", &dde::UserCalibration::steps, "Adaptation steps behind it (0: the initial guess).")
      .def_readonly("keyframes", &dde::UserCalibration::keyframes, "Representative frames it was learnt from.")
      .def("__repr__", [](const dde::UserCalibration& user) {
        return "UserCalibration(track=" + std::to_string(user.track) + ", user=" + std::to_string(user.user) +
               ", steps=" + std::to_string(user.steps) + ", keyframes=" + std::to_string(user.keyframes) + ")";
      });

  py::class_<dde::Calibration>(m, "Calibration", "What adaptation has learnt so far (paper section 5).")
      .def_readonly("focal", &dde::Calibration::focal, "The focal length in pixels; 0 while not estimated yet.")
      .def_readonly("focal_steps", &dde::Calibration::focalSteps, "Adaptation steps behind the focal length.")
      .def_readonly("users", &dde::Calibration::users, "A list of UserCalibration, one per tracked user.")
      .def("__repr__", [](const dde::Calibration& c) {
        return "Calibration(focal=" + reprOf(c.focal) + ", focal_steps=" + std::to_string(c.focalSteps) +
               ", users=" + std::to_string(c.users.size()) + ")";
      });

  py::class_<dde::RunSummary>(m, "RunSummary", "What dde.run() did.")
      .def_readonly("frames", &dde::RunSummary::frames, "Frames the graph ran.")
      .def_readonly("seconds", &dde::RunSummary::seconds, "Wall time of the run.")
      .def_readonly("stopped", &dde::RunSummary::stopped, "A node (a closed preview window) ended it early.")
      .def_property_readonly(
          "frames_per_second",
          [](const dde::RunSummary& s) { return s.seconds > 0 ? double(s.frames) / s.seconds : 0.0; },
          "frames / seconds (0 for an empty run).")
      .def("__repr__", [](const dde::RunSummary& s) {
        return "RunSummary(frames=" + std::to_string(s.frames) + ", seconds=" + reprOf(s.seconds) +
               ", stopped=" + (s.stopped ? "True" : "False") + ")";
      });

  py::class_<PyTracker>(m, "Tracker", R"doc(Tracker(graph=None, video=None, **params)

The tracker running a YAML graph, as `dde run` does, with frames handed in by track() and each
frame's faces handed back.

graph: a graph file with one AppSink (and an AppSource unless it has its own source); relative
  paths are looked up in the working folder, then in the installed share/dde. None:
  graphs/embedded.yaml, the main job's tracker.
video: a video file; the graph's AppSource becomes a VideoFile reading it and the tracker is
  iterated (`for frame in tracker`) instead of fed.
params: overrides as `dde run --set`: a node parameter as **{"smooth.beta": 0.1} or
  smooth__beta=0.1 ("__" stands for "."), or a graph key (feedback_delay=4, max_in_flight=2);
  values bool, int, float or str.

Loading the graph and its models happens here, without the GIL. Raises GraphError (listing
every mistake in the graph or the params), RunError (a node cannot open: a missing model or
video), TypeError (a value of another type).

A tracker runs its graph on threads of its own until close() (or `with`, or garbage
collection) ends it: frames in flight finish, recorders write their last lines. Calls from
several Python threads are serialised. Results are plain objects that outlive the tracker.)doc")
      .def(py::init([](const py::object& graph, const py::object& video, const py::kwargs& params) {
             dde::TrackerOptions options;
             options.graph = pathArgument(graph, "graph");
             options.video = pathArgument(video, "video");
             options.params = overridesOf(params);
             return std::make_unique<PyTracker>(std::move(options));
           }),
           py::arg("graph") = py::none(), py::arg("video") = py::none(),
           "__init__(self, graph: str | os.PathLike | None = None, video: str | os.PathLike | None = None, "
           "**params: bool | int | float | str) -> None")
      .def(
          "track",
          [](PyTracker& self, const py::object& frame, double seconds) {
            const dde::ImageView view = viewOf(frame);  // FRAME stays referenced (alive) during the call
            dde::TrackedFrame result = self.locked([&](dde::Tracker& t) { return t.track(view, seconds); });
            return frameOf(result);
          },
          py::arg("frame"), py::arg("seconds"),
          R"doc(track(self, frame: numpy.ndarray, seconds: float) -> TrackedFrame

Tracks one frame and returns its result once every node of the graph has seen it.

frame: a uint8 array HxWx3 (BGR), HxWx4 (BGRA, alpha ignored) or HxW / HxWx1 (gray), read in
  place (no conversion or copy in Python; the tracker keeps its own BGR copy): each row's
  pixels must be contiguous, rows may be any stride apart (a crop such as
  frame[10:200, 20:300] is fine, frame[:, ::2] is not).
seconds: the frame's time; must increase from call to call.

Raises TypeError (not a uint8 ndarray), InvalidArgumentError (a ValueError: bad shape,
channels, layout, empty frame or a time that does not increase), UsageError (the graph has
its own source: iterate the tracker instead), ClosedError, RunError (a node failed; the
tracker is closed). The GIL is released while the frame is tracked.)doc")
      .def(
          "__next__",
          [](PyTracker& self) {
            std::optional<dde::TrackedFrame> result = self.locked([](dde::Tracker& t) { return t.next(); });
            if (!result) throw py::stop_iteration();
            return frameOf(*result);
          },
          "__next__(self) -> TrackedFrame\n\nThe next result of a graph with its own source (a video=, a camera); "
          "StopIteration once the source has ended. Raises UsageError when the graph takes frames from track().")
      .def("__iter__", [](py::object self) { return self; }, "__iter__(self) -> Tracker")
      .def(
          "calibration", [](PyTracker& self) { return self.locked([](dde::Tracker& t) { return t.calibration(); }); },
          "calibration(self) -> Calibration\n\nThe latest calibration that reached the AppSink's CALIBRATION input "
          "(focal 0 and no users without one); still readable after close().")
      .def_property_readonly(
          "takes_frames", [](PyTracker& self) { return self.locked([](dde::Tracker& t) { return t.takesFrames(); }); },
          "Whether frames come from track() (the graph has an AppSource); False: iterate the tracker.")
      .def_property_readonly(
          "frames_per_second",
          [](PyTracker& self) { return self.locked([](dde::Tracker& t) { return t.framesPerSecond(); }); },
          "Frames per second the graph ran at so far (frames over wall time since it started).")
      .def_property_readonly(
          "closed", [](PyTracker& self) { return self.locked([](dde::Tracker& t) { return t.closed(); }); },
          "Whether close() was called (or a node failed).")
      .def_property_readonly("graph", &PyTracker::graph, "The graph file as given ('' for graphs/embedded.yaml).")
      .def_property_readonly("video", &PyTracker::video, "The video file as given ('' for none).")
      .def(
          "close", [](PyTracker& self) { self.locked([](dde::Tracker& t) { t.close(); }); },
          "close(self) -> None\n\nEnds the stream and waits for the graph to finish (frames in flight finish, "
          "recorders write their last lines). Idempotent; raises RunError (once) when a node failed on the way. "
          "After it track() and iteration raise ClosedError; calibration() still reads the last calibration.")
      .def("__enter__", [](py::object self) { return self; }, "__enter__(self) -> Tracker")
      .def(
          "__exit__",
          [](PyTracker& self, const py::args&) {
            self.locked([](dde::Tracker& t) { t.close(); });
            return false;
          },
          "__exit__(self, *exc_info) -> bool\n\nclose(); exceptions propagate.")
      .def("__repr__", [](PyTracker& self) {
        const bool closed = self.locked([](dde::Tracker& t) { return t.closed(); });
        std::string text = "<dde.Tracker graph=" + std::string(py::repr(py::str(self.graph().empty() ? "graphs/embedded.yaml" : self.graph())));
        if (!self.video().empty()) text += " video=" + std::string(py::repr(py::str(self.video())));
        return text + (closed ? " closed>" : ">");
      });

  m.def(
      "run",
      [](const py::object& graph, const py::kwargs& overrides) {
        const std::string file = pathArgument(graph, "graph");
        if (file.empty()) throw py::type_error("run: expected a graph file, got None");
        const std::vector<std::string> params = overridesOf(overrides);
        py::gil_scoped_release unlocked;
        return dde::runGraph(file, params);
      },
      py::arg("graph"),
      R"doc(run(graph: str | os.PathLike, **overrides: bool | int | float | str) -> RunSummary

Runs GRAPH to the end of its own source, as `dde run GRAPH --set ...` does (without the
progress line), and returns what it did. OVERRIDES as Tracker's params. The GIL is released
during the run. Raises GraphError or RunError.)doc");

  py::class_<VideoReader>(m, "VideoReader", R"doc(The frames of a video file, as read_video() yields them.

Iterating gives (frame, seconds): frame an HxWx3 uint8 BGR array (a new one each time),
seconds the frame's position over the file's frame rate, exactly as the VideoFile node of a
graph with the same path, max_frames and max_width emits them. Usable as a context manager.)doc")
      .def(py::init([](const py::object& path, std::int64_t maxFrames, int maxWidth) {
             return std::make_unique<VideoReader>(pathArgument(path, "path"), maxFrames, maxWidth);
           }),
           py::arg("path"), py::arg("max_frames") = 0, py::arg("max_width") = 0,
           "__init__(self, path: str | os.PathLike, max_frames: int = 0, max_width: int = 0) -> None")
      .def("__iter__", [](py::object self) { return self; }, "__iter__(self) -> VideoReader")
      .def(
          "__next__",
          [](VideoReader& self) {
            auto frame = self.next();
            if (!frame) throw py::stop_iteration();
            return py::make_tuple(std::move(frame->first), frame->second);
          },
          "__next__(self) -> tuple[numpy.ndarray, float]")
      .def_property_readonly("fps", &VideoReader::fps, "The file's frame rate (30 when it names none).")
      .def_property_readonly("frame_count", &VideoReader::frameCount,
                             "The frame count the container states (an estimate; 0 when unknown).")
      .def_property_readonly("path", &VideoReader::path, "The file.")
      .def("close", &VideoReader::close, "close(self) -> None\n\nReleases the file; iteration then ends.")
      .def("__enter__", [](py::object self) { return self; }, "__enter__(self) -> VideoReader")
      .def(
          "__exit__",
          [](VideoReader& self, const py::args&) {
            self.close();
            return false;
          },
          "__exit__(self, *exc_info) -> bool");
}
