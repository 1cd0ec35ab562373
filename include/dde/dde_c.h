/* The tracker from C (and from anything that calls C: C# P/Invoke, ctypes, FFI): the C++ API
 * of <dde/tracker.h> behind opaque handles, with errors as status codes plus a message.
 *
 *   #include <dde/dde_c.h>
 *
 *   dde_tracker* tracker = NULL;
 *   if (dde_tracker_create(NULL, NULL, 0, NULL, &tracker) != DDE_OK) {  // graphs/embedded.yaml
 *     fprintf(stderr, "%s\n", dde_last_error());
 *     return 1;
 *   }
 *   for (;;) {
 *     dde_frame* frame = NULL;            // one frame's result
 *     float jaw_open;
 *     int faces = 0;
 *     if (dde_tracker_track(tracker, bgr, width, height, 3, 0, seconds, &frame) != DDE_OK) break;
 *     dde_frame_face_count(frame, &faces);
 *     if (faces > 0 && dde_face_blendshape(frame, 0, "jawOpen", &jaw_open) == DDE_OK)
 *       printf("jawOpen %.2f\n", jaw_open);
 *     dde_frame_free(frame);
 *   }
 *   if (dde_tracker_close(tracker) != DDE_OK) fprintf(stderr, "%s\n", dde_last_error());
 *   dde_tracker_destroy(tracker);
 *
 * Errors: every function that can fail returns an int status, DDE_OK (0) or one of the
 * DDE_ERROR_* codes (dde::Error::Code's numbers, plus DDE_ERROR_INTERNAL), and leaves a
 * one-sentence message for dde_last_error(). Every pointer argument is checked: NULL where a
 * pointer is needed is DDE_ERROR_INVALID_ARGUMENT with a message naming the argument. No C++
 * exception ever leaves these functions. On failure the outputs are left as they were, except
 * the handles of *_create/_track/_next/_calibration, which are set to NULL.
 *
 * Ownership: a handle the library hands out (dde_tracker, dde_frame, dde_calibration) is the
 * caller's, to be released exactly once by its _destroy or _free function (each NULL-safe).
 * Pixels, strings and arrays the caller passes in stay the caller's and are read only during
 * the call. Strings the library returns (dde_last_error, dde_version, dde_blendshape_name)
 * are the library's: never free them.
 *
 * Threads and lifetime (as <dde/tracker.h>): a tracker runs its graph on threads of its own
 * from dde_tracker_create to dde_tracker_close. One tracker's functions are not to be called
 * from two threads at once; distinct trackers are independent and may run side by side.
 * Results (dde_frame, dde_calibration) are plain values: they stay valid after their tracker
 * is closed or destroyed, and may be read from any thread, from several at once. Closing
 * ends the stream: frames in flight finish, recorders write their last lines, every node
 * closes; after it dde_tracker_track and dde_tracker_next return DDE_ERROR_CLOSED, while the
 * calibration and the other queries stay readable. dde_tracker_destroy closes a tracker still
 * open, but cannot report a failure on the way: call dde_tracker_close first to see it. The
 * nodes log to stderr.
 *
 * Link with -ldde (CMake: find_package(dde) and target_link_libraries(app dde::dde)).
 * examples/c/README.md shows a program and the same calls from C#. */
#ifndef DDE_DDE_C_H
#define DDE_DDE_C_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes. 1 to 5 are dde::Error::Code's (include/dde/tracker.h). */
enum {
  DDE_OK = 0,
  DDE_ERROR_INVALID_ARGUMENT = 1, /* a NULL pointer, a bad image, time, option, index or name */
  DDE_ERROR_GRAPH = 2,            /* the graph file cannot be read or is not valid (every mistake listed) */
  DDE_ERROR_RUN = 3,              /* a node failed while running; the tracker is closed */
  DDE_ERROR_CLOSED = 4,           /* the tracker was closed */
  DDE_ERROR_USAGE = 5,            /* track on a graph without an AppSource, next on one with it */
  DDE_ERROR_INTERNAL = 6          /* out of memory, or a failure the C++ API does not name */
};

#define DDE_LANDMARK_COUNT 68   /* the 300-W / iBUG points, 0-based */
#define DDE_BLENDSHAPE_COUNT 52 /* ARKit's, in the order of dde_blendshape_name() */

/* The subject's eyes, for dde_face_eye. */
enum {
  DDE_EYE_LEFT = 0, /* the subject's left eye, landmarks 42-47 */
  DDE_EYE_RIGHT = 1 /* the subject's right eye, landmarks 36-41 */
};

typedef struct dde_tracker dde_tracker;         /* a running graph */
typedef struct dde_frame dde_frame;             /* one frame's result: its faces */
typedef struct dde_calibration dde_calibration; /* a copy of what adaptation has learnt */

/* The message of the last call on this thread that failed ("" before any failure; a call
 * that succeeds leaves it as it was). Valid until the next failing call on this thread. */
const char* dde_last_error(void);

/* The library's version, "MAJOR.MINOR.PATCH". */
const char* dde_version(void);

/* ---- Trackers ---- */

/* Loads and validates a graph, opens its nodes (the models load here) and starts it.
 * GRAPH: a YAML graph file with one AppSink (and an AppSource, unless it has its own
 *   source); a relative path is looked up in the working folder, then in the installed
 *   share/dde. NULL or "": graphs/embedded.yaml, the main job's tracker.
 * PARAMS: PARAM_COUNT overrides as `dde run --set` takes them, "node.param=value" or a graph
 *   key ("feedback_delay=4"); may be NULL when PARAM_COUNT is 0.
 * VIDEO: NULL or "": frames come from dde_tracker_track; else the graph's AppSource becomes
 *   a VideoFile reading this file, and dde_tracker_next returns its results.
 * *OUT: the new tracker, or NULL on failure.
 * Returns DDE_ERROR_GRAPH listing every mistake of the graph (a missing file is named),
 * DDE_ERROR_RUN when a node cannot open. */
int dde_tracker_create(const char* graph, const char* const* params, int param_count, const char* video,
                       dde_tracker** out);

/* Tracks one frame and hands back its result once every node has seen it.
 * PIXELS: HEIGHT rows of WIDTH pixels, 8 bits per channel; CHANNELS 3: BGR, 4: BGRA (alpha
 *   ignored), 1: gray. STRIDE: bytes from one row to the next; 0: WIDTH * CHANNELS. The pixels
 *   are read during the call only (the tracker keeps its own copy).
 * SECONDS: the frame's time; it must increase from call to call.
 * *OUT: the result, the caller's to dde_frame_free; NULL on failure.
 * Returns DDE_ERROR_INVALID_ARGUMENT for a bad image or time, DDE_ERROR_USAGE when the graph
 * has no AppSource, DDE_ERROR_RUN when a node failed, DDE_ERROR_CLOSED after close. */
int dde_tracker_track(dde_tracker* tracker, const uint8_t* pixels, int width, int height, int channels,
                      size_t stride, double seconds, dde_frame** out);

/* The next result of a graph with its own source (a VIDEO given to dde_tracker_create, or a
 * VideoFile in the graph): DDE_OK with *OUT the result (the caller's to dde_frame_free), or
 * DDE_OK with *OUT NULL once the source has ended. Returns DDE_ERROR_USAGE when the graph
 * takes frames from dde_tracker_track, DDE_ERROR_RUN when a node failed. */
int dde_tracker_next(dde_tracker* tracker, dde_frame** out);

/* *TAKES_FRAMES: 1 when frames come from dde_tracker_track (the graph has an AppSource), else 0. */
int dde_tracker_takes_frames(const dde_tracker* tracker, int* takes_frames);

/* *FPS: the frames per second the graph ran at so far (frames over wall time since it started). */
int dde_tracker_frames_per_second(const dde_tracker* tracker, double* fps);

/* Ends the stream and waits for the graph to finish. Idempotent; returns DDE_ERROR_RUN when a
 * node failed on the way (once), else DDE_OK. */
int dde_tracker_close(dde_tracker* tracker);

/* *CLOSED: 1 once the tracker is closed (by dde_tracker_close or a node's failure), else 0. */
int dde_tracker_is_closed(const dde_tracker* tracker, int* closed);

/* Closes the tracker if still open (a failure on the way is not reported) and frees it.
 * NULL does nothing. Results already handed out stay valid. */
void dde_tracker_destroy(dde_tracker* tracker);

/* Runs a graph to the end of its own source, as `dde run GRAPH --set ...` does (without the
 * progress line). GRAPH and PARAMS as for dde_tracker_create (GRAPH required). *FRAMES: the
 * frames it ran; *SECONDS: its wall time; *STOPPED: 1 when a node (a closed preview window)
 * ended it early. Returns DDE_ERROR_GRAPH or DDE_ERROR_RUN. */
int dde_run_graph(const char* graph, const char* const* params, int param_count, int64_t* frames,
                  double* seconds, int* stopped);

/* ---- One frame's result ---- */

/* *INDEX: 0, 1, 2, ... in the order the frames entered. */
int dde_frame_index(const dde_frame* frame, int64_t* index);
/* *SECONDS: the frame's time. */
int dde_frame_seconds(const dde_frame* frame, double* seconds);
/* *COUNT: the faces tracked on the frame (0 when none). */
int dde_frame_face_count(const dde_frame* frame, int* count);
/* Frees a result. NULL does nothing. */
void dde_frame_free(dde_frame* frame);

/* A face of a frame: FACE is its index, 0 to the face count - 1 (another index is
 * DDE_ERROR_INVALID_ARGUMENT). The arrays are the caller's, of the length given. */

/* *ID: the track's number, stable while the same person stays tracked. */
int dde_face_id(const dde_frame* frame, int face, int* id);
/* *USER: whose identity; changes when a new user is detected. */
int dde_face_user(const dde_frame* frame, int face, uint64_t* user);
/* XY[2 * DDE_LANDMARK_COUNT]: the 68 landmarks as x0, y0, x1, y1, ... in image pixels. */
int dde_face_landmarks(const dde_frame* frame, int face, float* xy);
/* WXYZ[4]: the head's rotation as a unit quaternion (w, x, y, z), model -> camera space. */
int dde_face_rotation(const dde_frame* frame, int face, double* wxyz);
/* XYZ[3]: the head's translation in centimetres, camera space (OpenCV's axes). */
int dde_face_translation(const dde_frame* frame, int face, double* xyz);
/* *FOCAL: the camera's focal length in pixels. */
int dde_face_focal(const dde_frame* frame, int face, double* focal);
/* WEIGHTS[DDE_BLENDSHAPE_COUNT]: the 52 ARKit weights in [0, 1], in dde_blendshape_name() order. */
int dde_face_blendshapes(const dde_frame* frame, int face, float* weights);
/* *WEIGHT: the weight of the blendshape NAME ("jawOpen"); an unknown name is
 * DDE_ERROR_INVALID_ARGUMENT. */
int dde_face_blendshape(const dde_frame* frame, int face, const char* name, float* weight);
/* *CONFIDENCE: P(face) of the tracked crop, in [0, 1]. */
int dde_face_confidence(const dde_frame* frame, int face, double* confidence);
/* *KEYFRAME: 1 when the frame was chosen as a representative frame for adaptation, else 0. */
int dde_face_keyframe(const dde_frame* frame, int face, int* keyframe);
/* One eye, EYE being DDE_EYE_LEFT or DDE_EYE_RIGHT (the subject's). *FOUND: 1 when its pupil
 * was located, else 0 (a closed eye, a face too small), and then PUPIL_XY, YAW and PITCH are
 * 0, as in the C++ API. PUPIL_XY[2]: the pupil in image pixels. *YAW, *PITCH: the gaze in
 * radians in the head's frame, > 0 towards the subject's left and up. *OPENING: lid distance
 * over corner distance (~0.3 open, ~0.05 shut), NaN where it was not measured. */
int dde_face_eye(const dde_frame* frame, int face, int eye, int* found, float* pupil_xy, double* yaw,
                 double* pitch, double* opening);

/* ---- Blendshape names ---- */

/* DDE_BLENDSHAPE_COUNT (52). */
int dde_blendshape_count(void);
/* The name of blendshape INDEX ("eyeBlinkLeft", ..., "tongueOut", Apple's documented order);
 * NULL (and a message for dde_last_error) for an index outside 0 to 51. */
const char* dde_blendshape_name(int index);
/* The index of the blendshape NAME, or -1 for an unknown name or NULL. */
int dde_blendshape_index(const char* name);

/* ---- Calibration: what adaptation has learnt (paper §5) ---- */

/* *OUT: a copy of the latest calibration that reached the graph's AppSink (no users and focal
 * 0 without one; still readable after close), the caller's to dde_calibration_free; NULL on
 * failure. A copy, so that the calls below read one consistent state while adaptation goes on. */
int dde_tracker_calibration(const dde_tracker* tracker, dde_calibration** out);
/* *FOCAL: the camera's focal length in pixels (0: not estimated yet); *STEPS: the adaptation
 * steps behind it. */
int dde_calibration_focal(const dde_calibration* calibration, double* focal, int* steps);
/* *COUNT: the users calibrated. */
int dde_calibration_user_count(const dde_calibration* calibration, int* count);
/* User USER (0 to the user count - 1): *TRACK its face's id (dde_face_id), *ID its user
 * number (dde_face_user), *STEPS the adaptation steps behind it (0: the initial guess),
 * *KEYFRAMES the representative frames it was learnt from. */
int dde_calibration_user(const dde_calibration* calibration, int user, int* track, uint64_t* id, int* steps,
                         int* keyframes);
/* User USER's identity coefficients of the face model into BUFFER[CAPACITY]; *COUNT: how many
 * it has. CAPACITY 0 (BUFFER may then be NULL) only asks for *COUNT; a CAPACITY smaller than
 * the count is DDE_ERROR_INVALID_ARGUMENT, with *COUNT still set. */
int dde_calibration_identity(const dde_calibration* calibration, int user, double* buffer, size_t capacity,
                             size_t* count);
/* Frees a calibration. NULL does nothing. */
void dde_calibration_free(dde_calibration* calibration);

#ifdef __cplusplus
}
#endif

#endif /* DDE_DDE_C_H */
