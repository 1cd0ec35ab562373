/* The C API (include/dde/dde_c.h) as a C program uses it, compiled as C99: tracking the
 * sample clip's first frames (binary PPMs that frames.yaml wrote, as a C program cannot
 * decode MP4), every kind of bad argument, a closed tracker, and 1,000 trackers created and
 * destroyed (the ASan build's LeakSanitizer checks that nothing is left at exit).
 *
 *   c_api_test FRAMES_DIR VIDEO    (run from the source folder, as CTest does)
 *
 * FRAMES_DIR holds 00000.ppm, 00001.ppm, ...; VIDEO is the clip they came from. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dde/dde_c.h>

#if defined(__SANITIZE_ADDRESS__)
#define DDE_TEST_UNDER_ASAN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DDE_TEST_UNDER_ASAN
#endif
#endif

#ifndef DDE_EXPECTED_VERSION
#error "CMakeLists.txt defines DDE_EXPECTED_VERSION, the project's version"
#endif

enum { kFrames = 10 };        /* frames tracked from FRAMES_DIR */
static const double kFps = 25; /* the sample clip's frame rate */

static int failures = 0;

#define CHECK(condition)                                                                             \
  do {                                                                                               \
    if (!(condition)) {                                                                              \
      fprintf(stderr, "%s:%d: CHECK(%s) failed (dde_last_error: %s)\n", __FILE__, __LINE__, #condition, \
              dde_last_error());                                                                     \
      ++failures;                                                                                    \
    }                                                                                                \
  } while (0)

/* CALL returns EXPECTED and, when NEEDLE is not NULL, leaves a message that contains it. */
#define CHECK_STATUS(call, expected, needle) checkStatus((call), (expected), (needle), #call, __LINE__)

static void checkStatus(int status, int expected, const char* needle, const char* call, int line) {
  const char* message = dde_last_error();
  if (status != expected) {
    fprintf(stderr, "%s:%d: %s returned %d, expected %d (dde_last_error: %s)\n", __FILE__, line, call, status,
            expected, message);
    ++failures;
  } else if (needle && !strstr(message, needle)) {
    fprintf(stderr, "%s:%d: %s: the message does not name '%s': %s\n", __FILE__, line, call, needle, message);
    ++failures;
  }
}

/* The process's resident memory in MB (Linux), or -1. */
static double residentMb(void) {
  long pages = -1, resident = -1;
  FILE* file = fopen("/proc/self/statm", "r");
  if (!file) return -1;
  if (fscanf(file, "%ld %ld", &pages, &resident) != 2) resident = -1;
  fclose(file);
  return resident < 0 ? -1 : (double)resident * 4096.0 / 1048576.0;
}

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- Frames ---- */

typedef struct {
  int width, height;
  unsigned char* bgr; /* width * height * 3 bytes, rows packed */
} Image;

/* Skips white space and '#' comments in a PPM header. */
static void skipSpace(FILE* file) {
  int c;
  while ((c = fgetc(file)) != EOF) {
    if (c == '#') {
      while ((c = fgetc(file)) != EOF && c != '\n') {
      }
    } else if (c != ' ' && c != '\t' && c != '\r' && c != '\n') {
      ungetc(c, file);
      return;
    }
  }
}

/* Reads a binary PPM (P6, maxval 255: RGB) as BGR; returns 0 and prints why on failure. */
static int readPpm(const char* path, Image* image) {
  FILE* file = fopen(path, "rb");
  char magic[3] = {0};
  int maxval = 0;
  size_t size, i;
  image->bgr = NULL;
  if (!file) {
    fprintf(stderr, "cannot open %s\n", path);
    return 0;
  }
  if (fread(magic, 1, 2, file) != 2 || strcmp(magic, "P6") != 0) {
    fprintf(stderr, "%s is not a binary PPM (P6)\n", path);
    fclose(file);
    return 0;
  }
  skipSpace(file);
  if (fscanf(file, "%d", &image->width) != 1) image->width = 0;
  skipSpace(file);
  if (fscanf(file, "%d", &image->height) != 1) image->height = 0;
  skipSpace(file);
  if (fscanf(file, "%d", &maxval) != 1) maxval = 0;
  fgetc(file); /* the one white-space byte before the pixels */
  if (image->width <= 0 || image->height <= 0 || maxval != 255) {
    fprintf(stderr, "%s: expected a width, a height and maxval 255\n", path);
    fclose(file);
    return 0;
  }
  size = (size_t)image->width * (size_t)image->height * 3;
  image->bgr = malloc(size);
  if (!image->bgr || fread(image->bgr, 1, size, file) != size) {
    fprintf(stderr, "%s: truncated pixels\n", path);
    free(image->bgr);
    image->bgr = NULL;
    fclose(file);
    return 0;
  }
  fclose(file);
  for (i = 0; i < size; i += 3) { /* RGB -> BGR */
    const unsigned char red = image->bgr[i];
    image->bgr[i] = image->bgr[i + 2];
    image->bgr[i + 2] = red;
  }
  return 1;
}

static int readFrames(const char* dir, Image* frames, int count) {
  char path[4096];
  int i;
  for (i = 0; i < count; ++i) {
    snprintf(path, sizeof path, "%s/%05d.ppm", dir, i);
    if (!readPpm(path, &frames[i])) return 0;
  }
  return 1;
}

/* ---- Checks of one face ---- */

static void checkFace(const dde_frame* frame, int face, const Image* image) {
  float xy[2 * DDE_LANDMARK_COUNT], weights[DDE_BLENDSHAPE_COUNT], weight = -1, pupil[2];
  double rotation[4], translation[3], focal = 0, confidence = -1, yaw, pitch, opening, norm;
  int id = -1, keyframe = -1, found = -1, i, eye, outside = 0, outOfRange = 0;
  uint64_t user = 0;

  CHECK_STATUS(dde_face_id(frame, face, &id), DDE_OK, NULL);
  CHECK(id >= 0);
  CHECK_STATUS(dde_face_user(frame, face, &user), DDE_OK, NULL);
  CHECK(user >= 1); /* TrackStart numbers users from 1 */

  CHECK_STATUS(dde_face_landmarks(frame, face, xy), DDE_OK, NULL);
  for (i = 0; i < DDE_LANDMARK_COUNT; ++i)
    if (!(xy[2 * i] >= 0 && xy[2 * i] < image->width && xy[2 * i + 1] >= 0 && xy[2 * i + 1] < image->height))
      ++outside;
  CHECK(outside == 0);

  CHECK_STATUS(dde_face_blendshapes(frame, face, weights), DDE_OK, NULL);
  for (i = 0; i < DDE_BLENDSHAPE_COUNT; ++i)
    if (!(weights[i] >= 0 && weights[i] <= 1)) ++outOfRange;
  CHECK(outOfRange == 0);
  CHECK_STATUS(dde_face_blendshape(frame, face, "jawOpen", &weight), DDE_OK, NULL);
  CHECK(weight == weights[dde_blendshape_index("jawOpen")]);

  CHECK_STATUS(dde_face_rotation(frame, face, rotation), DDE_OK, NULL);
  norm = sqrt(rotation[0] * rotation[0] + rotation[1] * rotation[1] + rotation[2] * rotation[2] +
              rotation[3] * rotation[3]);
  CHECK(fabs(norm - 1) < 1e-6);
  CHECK_STATUS(dde_face_translation(frame, face, translation), DDE_OK, NULL);
  CHECK(translation[2] > 10 && translation[2] < 500); /* in front of the camera, in cm */
  CHECK_STATUS(dde_face_focal(frame, face, &focal), DDE_OK, NULL);
  CHECK(focal > 0);
  CHECK_STATUS(dde_face_confidence(frame, face, &confidence), DDE_OK, NULL);
  CHECK(confidence >= 0 && confidence <= 1);
  CHECK_STATUS(dde_face_keyframe(frame, face, &keyframe), DDE_OK, NULL);
  CHECK(keyframe == 0 || keyframe == 1);

  for (eye = DDE_EYE_LEFT; eye <= DDE_EYE_RIGHT; ++eye) {
    CHECK_STATUS(dde_face_eye(frame, face, eye, &found, pupil, &yaw, &pitch, &opening), DDE_OK, NULL);
    CHECK(found == 0 || found == 1);
    if (found) {
      CHECK(pupil[0] >= 0 && pupil[0] < image->width && pupil[1] >= 0 && pupil[1] < image->height);
      CHECK(fabs(yaw) < 1.6 && fabs(pitch) < 1.6);
    } else {
      CHECK(pupil[0] == 0 && pupil[1] == 0 && yaw == 0 && pitch == 0);
    }
    CHECK(isnan(opening) || (opening >= 0 && opening < 2));
  }

  /* Bad arguments of the accessors. */
  CHECK_STATUS(dde_face_id(frame, face + 1, &id), DDE_ERROR_INVALID_ARGUMENT, "face index");
  CHECK_STATUS(dde_face_id(frame, -1, &id), DDE_ERROR_INVALID_ARGUMENT, "face index");
  CHECK_STATUS(dde_face_id(NULL, face, &id), DDE_ERROR_INVALID_ARGUMENT, "'frame'");
  CHECK_STATUS(dde_face_landmarks(frame, face, NULL), DDE_ERROR_INVALID_ARGUMENT, "'xy'");
  CHECK_STATUS(dde_face_blendshapes(frame, face, NULL), DDE_ERROR_INVALID_ARGUMENT, "'weights'");
  CHECK_STATUS(dde_face_blendshape(frame, face, "jawClosedd", &weight), DDE_ERROR_INVALID_ARGUMENT, "jawClosedd");
  CHECK_STATUS(dde_face_blendshape(frame, face, NULL, &weight), DDE_ERROR_INVALID_ARGUMENT, "'name'");
  CHECK_STATUS(dde_face_eye(frame, face, 2, &found, pupil, &yaw, &pitch, &opening), DDE_ERROR_INVALID_ARGUMENT,
               "DDE_EYE_LEFT");
  CHECK_STATUS(dde_face_eye(frame, face, DDE_EYE_LEFT, &found, pupil, &yaw, NULL, &opening),
               DDE_ERROR_INVALID_ARGUMENT, "'pitch'");
}

/* The calibration handle after testTracking's frames: one user, the face's (FACE_ID,
 * FACE_USER), with its identity; and its bad arguments. */
static void checkCalibration(dde_tracker* tracker, int faceId, uint64_t faceUser) {
  dde_calibration* calibration = NULL;
  double focal = -1, small[1], *identity;
  int steps = -1, users = -1, track, stepsOfUser, keyframes;
  uint64_t user;
  size_t count = 0, again = 0;
  CHECK_STATUS(dde_tracker_calibration(tracker, &calibration), DDE_OK, NULL);
  if (!calibration) return;
  CHECK_STATUS(dde_calibration_focal(calibration, &focal, &steps), DDE_OK, NULL);
  CHECK(focal > 0 && steps >= 1); /* adapted from the first representative frame on */
  CHECK_STATUS(dde_calibration_user_count(calibration, &users), DDE_OK, NULL);
  CHECK(users == 1);
  printf("calibration: focal %.1f (%d steps), %d users\n", focal, steps, users);
  CHECK_STATUS(dde_calibration_user(calibration, users, &track, &user, &stepsOfUser, &keyframes),
               DDE_ERROR_INVALID_ARGUMENT, "user index");
  CHECK_STATUS(dde_calibration_identity(calibration, users, NULL, 0, &count), DDE_ERROR_INVALID_ARGUMENT,
               "user index");
  CHECK_STATUS(dde_calibration_focal(NULL, &focal, &steps), DDE_ERROR_INVALID_ARGUMENT, "'calibration'");
  if (users > 0) {
    CHECK_STATUS(dde_calibration_user(calibration, 0, &track, &user, &stepsOfUser, &keyframes), DDE_OK, NULL);
    CHECK(track == faceId && user == faceUser && stepsOfUser >= 1 && keyframes >= 1);
    CHECK_STATUS(dde_calibration_identity(calibration, 0, NULL, 0, &count), DDE_OK, NULL);
    CHECK(count > 1);
    CHECK_STATUS(dde_calibration_identity(calibration, 0, small, 1, &again), DDE_ERROR_INVALID_ARGUMENT,
                 "buffer holds 1");
    CHECK(again == count);
    CHECK_STATUS(dde_calibration_identity(calibration, 0, NULL, count, &again), DDE_ERROR_INVALID_ARGUMENT,
                 "'buffer'");
    identity = malloc(count * sizeof *identity);
    CHECK_STATUS(dde_calibration_identity(calibration, 0, identity, count, &again), DDE_OK, NULL);
    CHECK(again == count && isfinite(identity[0]));
    free(identity);
  }
  dde_calibration_free(calibration);
}

/* ---- Tests ---- */

static void testNames(void) {
  int jaw = dde_blendshape_index("jawOpen");
  CHECK(dde_blendshape_count() == DDE_BLENDSHAPE_COUNT);
  CHECK(strcmp(dde_blendshape_name(0), "eyeBlinkLeft") == 0); /* Apple's documented order */
  CHECK(strcmp(dde_blendshape_name(DDE_BLENDSHAPE_COUNT - 1), "tongueOut") == 0);
  CHECK(jaw >= 0 && strcmp(dde_blendshape_name(jaw), "jawOpen") == 0);
  CHECK(dde_blendshape_name(DDE_BLENDSHAPE_COUNT) == NULL && strstr(dde_last_error(), "52"));
  CHECK(dde_blendshape_name(-1) == NULL);
  CHECK(dde_blendshape_index("jawOpened") == -1);
  CHECK(dde_blendshape_index(NULL) == -1);
  if (strcmp(dde_version(), DDE_EXPECTED_VERSION) != 0) {
    fprintf(stderr, "dde_version() is '%s', the project's is '%s'\n", dde_version(), DDE_EXPECTED_VERSION);
    ++failures;
  }
}

/* The default graph on the clip's first frames: one face, inside the image. With
 * feedback_delay (a repeatable run) adaptation's calibration of frame t reaches the tracker's
 * sink by frame t + 2, so it is there by the last frame. */
static void testTracking(const Image* frames) {
  const char* repeatable[] = {"feedback_delay=2"};
  dde_tracker* tracker = NULL;
  dde_frame* frame = NULL;
  int i, faces, withFace = 0, takes = -1, closed = -1, lastId = -1;
  int64_t index = -1;
  uint64_t lastUser = 0;
  double seconds = -1, fps = -1;
  const double start = now();
  CHECK_STATUS(dde_tracker_create(NULL, repeatable, 1, NULL, &tracker), DDE_OK, NULL);
  if (!tracker) return;
  printf("default graph created in %.2f s\n", now() - start);
  CHECK_STATUS(dde_tracker_takes_frames(tracker, &takes), DDE_OK, NULL);
  CHECK(takes == 1);
  for (i = 0; i < kFrames; ++i) {
    const Image* image = &frames[i];
    CHECK_STATUS(dde_tracker_track(tracker, image->bgr, image->width, image->height, 3, 0, i / kFps, &frame), DDE_OK,
                 NULL);
    if (!frame) continue;
    CHECK_STATUS(dde_frame_index(frame, &index), DDE_OK, NULL);
    CHECK(index == i);
    CHECK_STATUS(dde_frame_seconds(frame, &seconds), DDE_OK, NULL);
    CHECK(seconds == i / kFps);
    CHECK_STATUS(dde_frame_face_count(frame, &faces), DDE_OK, NULL);
    CHECK(faces == 0 || faces == 1); /* the graph tracks one face at most */
    if (faces == 1) {
      ++withFace;
      checkFace(frame, 0, image);
      CHECK_STATUS(dde_face_id(frame, 0, &lastId), DDE_OK, NULL);
      CHECK_STATUS(dde_face_user(frame, 0, &lastUser), DDE_OK, NULL);
    }
    dde_frame_free(frame);
  }
  printf("a face on %d of %d frames\n", withFace, kFrames);
  CHECK(withFace >= kFrames - 2); /* the face is found within the first frames and kept */
  CHECK_STATUS(dde_tracker_frames_per_second(tracker, &fps), DDE_OK, NULL);
  CHECK(fps > 0);
  checkCalibration(tracker, lastId, lastUser);

  /* Bad frames leave the tracker usable. */
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, frames[0].height, 2, 0, 1, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "channels");
  CHECK(frame == NULL);
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, 0, frames[0].height, 3, 0, 1, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "1x1");
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, 0, 3, 0, 1, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "1x1");
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, frames[0].height, 3, 10, 1, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "stride");
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, frames[0].height, 3, 0,
                                 (kFrames - 1) / kFps, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "increase");
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, frames[0].height, 3, 0, NAN, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "finite");
  CHECK_STATUS(dde_tracker_track(tracker, NULL, frames[0].width, frames[0].height, 3, 0, 1, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "'pixels'");
  CHECK_STATUS(dde_tracker_track(NULL, frames[0].bgr, frames[0].width, frames[0].height, 3, 0, 1, &frame),
               DDE_ERROR_INVALID_ARGUMENT, "'tracker'");
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, frames[0].height, 3, 0, 1, NULL),
               DDE_ERROR_INVALID_ARGUMENT, "'out'");
  CHECK_STATUS(dde_tracker_next(tracker, &frame), DDE_ERROR_USAGE, "track");
  CHECK_STATUS(dde_tracker_track(tracker, frames[0].bgr, frames[0].width, frames[0].height, 3, 0, 1, &frame),
               DDE_OK, NULL); /* still tracking after all that */
  dde_frame_free(frame);

  /* Closed: frames are refused, what was learnt stays readable. */
  CHECK_STATUS(dde_tracker_close(tracker), DDE_OK, NULL);
  CHECK_STATUS(dde_tracker_close(tracker), DDE_OK, NULL);
  CHECK_STATUS(dde_tracker_is_closed(tracker, &closed), DDE_OK, NULL);
  CHECK(closed == 1);
  CHECK_STATUS(dde_tracker_track(tracker, frames[1].bgr, frames[1].width, frames[1].height, 3, 0, 2, &frame),
               DDE_ERROR_CLOSED, "closed");
  CHECK(frame == NULL);
  CHECK_STATUS(dde_tracker_next(tracker, &frame), DDE_ERROR_CLOSED, "closed");
  CHECK_STATUS(dde_tracker_takes_frames(tracker, &takes), DDE_OK, NULL);
  CHECK(takes == 1);
  checkCalibration(tracker, lastId, lastUser); /* still readable */
  dde_tracker_destroy(tracker);
}

/* The same pixels as BGRA rows with padding and as gray: a face found in each (a fresh
 * tracker each, so each finds it from its own frame). */
static void testLayouts(const Image* image) {
  const int width = image->width, height = image->height;
  const size_t stride = (size_t)width * 4 + 12; /* 12 bytes of padding after each row */
  unsigned char* bgra = malloc(stride * (size_t)height);
  unsigned char* gray = malloc((size_t)width * (size_t)height);
  int x, y, layout;
  for (y = 0; y < height; ++y)
    for (x = 0; x < width; ++x) {
      const unsigned char* in = image->bgr + ((size_t)y * width + x) * 3;
      unsigned char* out = bgra + (size_t)y * stride + (size_t)x * 4;
      out[0] = in[0];
      out[1] = in[1];
      out[2] = in[2];
      out[3] = 255;
      gray[(size_t)y * width + x] = (unsigned char)((in[0] * 29 + in[1] * 150 + in[2] * 77) >> 8);
    }
  for (layout = 0; layout < 2; ++layout) {
    dde_tracker* tracker = NULL;
    dde_frame* frame = NULL;
    int faces = -1;
    CHECK_STATUS(dde_tracker_create(NULL, NULL, 0, NULL, &tracker), DDE_OK, NULL);
    if (!tracker) continue;
    if (layout == 0)
      CHECK_STATUS(dde_tracker_track(tracker, bgra, width, height, 4, stride, 0, &frame), DDE_OK, NULL);
    else
      CHECK_STATUS(dde_tracker_track(tracker, gray, width, height, 1, 0, 0, &frame), DDE_OK, NULL);
    if (frame) {
      CHECK_STATUS(dde_frame_face_count(frame, &faces), DDE_OK, NULL);
      CHECK(faces == 1);
      if (faces == 1) checkFace(frame, 0, image);
    }
    dde_frame_free(frame);
    CHECK_STATUS(dde_tracker_close(tracker), DDE_OK, NULL);
    dde_tracker_destroy(tracker);
  }
  free(bgra);
  free(gray);
}

/* Graphs and options that cannot make a tracker, and a graph with its own source. */
static void testGraphs(const char* video) {
  dde_tracker* tracker = (dde_tracker*)&failures; /* not NULL: a failed create must clear it */
  dde_frame* frame = NULL;
  const char* overrides[] = {"source.max_frames=3", NULL};
  const char* badOverride[] = {"nosuchnode.speed=2"};
  const char* missingModel[] = {"start.landmark_model=tests/api/c/no_such_model.bin"}; /* a node cannot open */
  int64_t index = -1, frames = -1;
  double seconds = -1;
  int takes = -1, count = 0, stopped = -1;
  unsigned char pixel[3] = {0, 0, 0};

  CHECK_STATUS(dde_tracker_create("tests/api/c/no_such_graph.yaml", NULL, 0, NULL, &tracker), DDE_ERROR_GRAPH,
               "no_such_graph.yaml");
  CHECK(tracker == NULL);
  CHECK_STATUS(dde_tracker_create("graphs/example.yaml", NULL, 0, NULL, &tracker), DDE_ERROR_GRAPH, "AppSink");
  CHECK_STATUS(dde_tracker_create(NULL, badOverride, 1, NULL, &tracker), DDE_ERROR_GRAPH, "nosuchnode");
  CHECK_STATUS(dde_tracker_create(NULL, missingModel, 1, NULL, &tracker), DDE_ERROR_RUN, "no_such_model.bin");
  CHECK(tracker == NULL);
  CHECK_STATUS(dde_tracker_create(NULL, overrides, 2, NULL, &tracker), DDE_ERROR_INVALID_ARGUMENT, "'params[1]'");
  CHECK_STATUS(dde_tracker_create(NULL, NULL, 1, NULL, &tracker), DDE_ERROR_INVALID_ARGUMENT, "'params'");
  CHECK_STATUS(dde_tracker_create(NULL, NULL, -1, NULL, &tracker), DDE_ERROR_INVALID_ARGUMENT, "param_count");
  CHECK_STATUS(dde_tracker_create(NULL, NULL, 0, NULL, NULL), DDE_ERROR_INVALID_ARGUMENT, "'out'");
  CHECK_STATUS(dde_tracker_create("graphs/example.yaml", NULL, 0, video, &tracker), DDE_ERROR_GRAPH, NULL);
  CHECK(tracker == NULL);

  /* The default graph on the clip itself: no track(), next() until the end. */
  CHECK_STATUS(dde_tracker_create(NULL, overrides, 1, video, &tracker), DDE_OK, NULL);
  if (tracker) {
    CHECK_STATUS(dde_tracker_takes_frames(tracker, &takes), DDE_OK, NULL);
    CHECK(takes == 0);
    CHECK_STATUS(dde_tracker_track(tracker, pixel, 1, 1, 3, 0, 0, &frame), DDE_ERROR_USAGE, "next()");
    for (;;) {
      CHECK_STATUS(dde_tracker_next(tracker, &frame), DDE_OK, NULL);
      if (!frame) break;
      CHECK_STATUS(dde_frame_index(frame, &index), DDE_OK, NULL);
      CHECK(index == count);
      ++count;
      dde_frame_free(frame);
    }
    CHECK(count == 3);
    CHECK_STATUS(dde_tracker_next(tracker, &frame), DDE_OK, NULL); /* still the end */
    CHECK(frame == NULL);
    CHECK_STATUS(dde_tracker_close(tracker), DDE_OK, NULL);
  }
  dde_tracker_destroy(tracker);

  /* A whole graph run, as dde run does. */
  {
    const char* shorter[] = {"source.count=20", "count.expect=20"};
    CHECK_STATUS(dde_run_graph("graphs/example.yaml", shorter, 2, &frames, &seconds, &stopped), DDE_OK, NULL);
    CHECK(frames == 20 && seconds > 0 && stopped == 0);
    CHECK_STATUS(dde_run_graph("tests/api/c/no_such_graph.yaml", NULL, 0, &frames, &seconds, &stopped),
                 DDE_ERROR_GRAPH, "no_such_graph.yaml");
    CHECK_STATUS(dde_run_graph(NULL, NULL, 0, &frames, &seconds, &stopped), DDE_ERROR_INVALID_ARGUMENT, "'graph'");
  }

  /* NULL handles. */
  dde_tracker_destroy(NULL);
  dde_frame_free(NULL);
  dde_calibration_free(NULL);
  CHECK_STATUS(dde_tracker_close(NULL), DDE_ERROR_INVALID_ARGUMENT, "'tracker'");
  CHECK_STATUS(dde_tracker_next(NULL, &frame), DDE_ERROR_INVALID_ARGUMENT, "'tracker'");
  CHECK_STATUS(dde_frame_face_count(NULL, &count), DDE_ERROR_INVALID_ARGUMENT, "'frame'");
  CHECK_STATUS(dde_tracker_is_closed(NULL, &count), DDE_ERROR_INVALID_ARGUMENT, "'tracker'");
}

/* Creating and destroying 1,000 trackers, and 1,000 that fail to open, leaves nothing behind
 * (LeakSanitizer reports at exit in the ASan build). A tracker of the default graph held
 * alive meanwhile keeps the models loaded, as a program that runs several would. */
static void testManyTrackers(const Image* image) {
  dde_tracker* holder = NULL;
  dde_tracker* tracker = NULL;
  dde_frame* frame = NULL;
  int i, created = 0;
  double start, warmMb = -1;
  CHECK_STATUS(dde_tracker_create(NULL, NULL, 0, NULL, &holder), DDE_OK, NULL);

  start = now();
  for (i = 0; i < 1000; ++i) {
    if (dde_tracker_create("tests/api/c/tiny.yaml", NULL, 0, NULL, &tracker) != DDE_OK) {
      fprintf(stderr, "tracker %d of tiny.yaml could not be created: %s\n", i, dde_last_error());
      ++failures;
      break;
    }
    ++created;
    if (i % 100 == 0) { /* one in a hundred tracks a frame before it goes */
      CHECK_STATUS(dde_tracker_track(tracker, image->bgr, image->width, image->height, 3, 0, 0, &frame), DDE_OK,
                   NULL);
      dde_frame_free(frame);
    }
    if (i % 2 == 0) CHECK_STATUS(dde_tracker_close(tracker), DDE_OK, NULL); /* the rest: destroy closes */
    dde_tracker_destroy(tracker);
    if (i == 99) warmMb = residentMb();
  }
  CHECK(created == 1000);
  printf("1000 trackers of tiny.yaml created and destroyed in %.2f s; resident memory %.1f MB after 100, %.1f MB "
         "after 1000\n",
         now() - start, warmMb, residentMb());
#ifndef DDE_TEST_UNDER_ASAN
  /* A coarse check for the normal build: 900 trackers that each left 10 KB would show. (ASan
   * holds freed memory in quarantine, so there LeakSanitizer's exact check at exit is the one.) */
  CHECK(residentMb() - warmMb < 9);
#endif

  start = now();
  for (i = 0; i < 1000; ++i)
    if (dde_tracker_create("tests/api/c/no_such_graph.yaml", NULL, 0, NULL, &tracker) != DDE_ERROR_GRAPH) {
      fprintf(stderr, "creation %d from a missing graph did not fail with DDE_ERROR_GRAPH\n", i);
      ++failures;
      break;
    }
  printf("1000 failed creations in %.2f s\n", now() - start);

  start = now();
  for (i = 0; i < 20; ++i) {
    CHECK_STATUS(dde_tracker_create(NULL, NULL, 0, NULL, &tracker), DDE_OK, NULL);
    dde_tracker_destroy(tracker);
  }
  printf("20 trackers of the default graph created and destroyed in %.2f s\n", now() - start);
  dde_tracker_destroy(holder);
}

int main(int argc, char** argv) {
  Image frames[kFrames];
  int i;
  if (argc != 3) {
    fprintf(stderr, "usage: c_api_test FRAMES_DIR VIDEO\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IONBF, 0); /* in order with stderr's messages */
  memset(frames, 0, sizeof frames);
  if (!readFrames(argv[1], frames, kFrames)) return 1;

  testNames();
  testTracking(frames);
  testLayouts(&frames[0]);
  testGraphs(argv[2]);
  testManyTrackers(&frames[0]);

  for (i = 0; i < kFrames; ++i) free(frames[i].bgr);
  if (failures) {
    fprintf(stderr, "c_api_test: %d checks failed\n", failures);
    return 1;
  }
  printf("c_api_test: all checks passed\n");
  return 0;
}
