/* track_frames: tracks a video's frames through the C API (<dde/dde_c.h>) and prints each
 * frame's jawOpen weight as CSV. The frames come as raw 8-bit BGR on stdin, as FFmpeg writes
 * them, or as binary PPM files (P6):
 *
 *   ffmpeg -loglevel error -i clip.mp4 -f rawvideo -pix_fmt bgr24 - | ./track_frames 1280 720
 *   ./track_frames --ppm frame0.ppm frame1.ppm ...
 *
 * Options before the frames: --fps N (the frames' rate, for their times; default 25),
 * --graph FILE (a graph with an AppSource and an AppSink; default graphs/embedded.yaml),
 * --set node.param=value (repeatable). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dde/dde_c.h>

enum { kMaxSets = 32 };

/* Skips white space and '#' comments in a PPM header. */
static void skip_space(FILE* file) {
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

/* Reads a binary PPM (RGB) into *BGR (reallocated as needed); returns 0 on failure. */
static int read_ppm(const char* path, unsigned char** bgr, size_t* capacity, int* width, int* height) {
  FILE* file = fopen(path, "rb");
  int maxval = 0, ok = 0;
  size_t size, i;
  if (!file) return 0;
  if (fgetc(file) == 'P' && fgetc(file) == '6') {
    skip_space(file);
    if (fscanf(file, "%d", width) == 1) {
      skip_space(file);
      if (fscanf(file, "%d", height) == 1) {
        skip_space(file);
        ok = fscanf(file, "%d", &maxval) == 1 && maxval == 255 && *width > 0 && *height > 0;
      }
    }
  }
  fgetc(file); /* the white-space byte before the pixels */
  size = ok ? (size_t)*width * (size_t)*height * 3 : 0;
  if (ok && size > *capacity) {
    unsigned char* grown = realloc(*bgr, size);
    ok = grown != NULL;
    if (ok) {
      *bgr = grown;
      *capacity = size;
    }
  }
  ok = ok && fread(*bgr, 1, size, file) == size;
  fclose(file);
  for (i = 0; ok && i < size; i += 3) { /* RGB -> BGR */
    const unsigned char red = (*bgr)[i];
    (*bgr)[i] = (*bgr)[i + 2];
    (*bgr)[i + 2] = red;
  }
  return ok;
}

/* Tracks one frame and prints "frame,seconds,faces,jawOpen" (jawOpen empty without a face). */
static int track_and_print(dde_tracker* tracker, const unsigned char* bgr, int width, int height, double seconds) {
  dde_frame* frame = NULL;
  int64_t index = 0;
  int faces = 0;
  float jaw_open = 0;
  if (dde_tracker_track(tracker, bgr, width, height, 3, 0, seconds, &frame) != DDE_OK) {
    fprintf(stderr, "track_frames: %s\n", dde_last_error());
    return 0;
  }
  dde_frame_index(frame, &index);
  dde_frame_face_count(frame, &faces);
  if (faces > 0 && dde_face_blendshape(frame, 0, "jawOpen", &jaw_open) == DDE_OK)
    printf("%lld,%.3f,%d,%.4f\n", (long long)index, seconds, faces, jaw_open);
  else
    printf("%lld,%.3f,%d,\n", (long long)index, seconds, faces);
  dde_frame_free(frame);
  return 1;
}

static int usage(void) {
  fprintf(stderr,
          "usage: track_frames [--fps N] [--graph FILE] [--set node.param=value ...] WIDTH HEIGHT < frames.bgr\n"
          "       track_frames [--fps N] [--graph FILE] [--set node.param=value ...] --ppm FILE...\n");
  return 2;
}

int main(int argc, char** argv) {
  const char* graph = NULL;
  const char* sets[kMaxSets];
  int set_count = 0, arg = 1, ok = 1, width = 0, height = 0;
  double fps = 25;
  long long frames = 0;
  unsigned char* bgr = NULL;
  size_t capacity = 0;
  dde_tracker* tracker = NULL;

  for (; arg + 1 < argc && strncmp(argv[arg], "--", 2) == 0 && strcmp(argv[arg], "--ppm") != 0; arg += 2) {
    if (strcmp(argv[arg], "--fps") == 0 && atof(argv[arg + 1]) > 0) fps = atof(argv[arg + 1]);
    else if (strcmp(argv[arg], "--graph") == 0) graph = argv[arg + 1];
    else if (strcmp(argv[arg], "--set") == 0 && set_count < kMaxSets) sets[set_count++] = argv[arg + 1];
    else return usage();
  }
  if (arg >= argc) return usage();
  if (strcmp(argv[arg], "--ppm") != 0) {
    if (arg + 2 != argc) return usage();
    width = atoi(argv[arg]);
    height = atoi(argv[arg + 1]);
    if (width <= 0 || height <= 0) return usage();
  }

  /* The models load here: a second or two. */
  if (dde_tracker_create(graph, sets, set_count, NULL, &tracker) != DDE_OK) {
    fprintf(stderr, "track_frames: %s\n", dde_last_error());
    return 1;
  }
  printf("frame,seconds,faces,jawOpen\n");
  if (width > 0) { /* raw BGR frames on stdin, one after the other */
    const size_t size = (size_t)width * (size_t)height * 3;
    bgr = malloc(size);
    while (ok && bgr && fread(bgr, 1, size, stdin) == size)
      ok = track_and_print(tracker, bgr, width, height, frames++ * (1.0 / fps)); /* as VideoFile times them */
  } else {
    for (++arg; ok && arg < argc; ++arg) {
      if (!read_ppm(argv[arg], &bgr, &capacity, &width, &height)) {
        fprintf(stderr, "track_frames: %s is not a readable binary PPM (P6, maxval 255)\n", argv[arg]);
        ok = 0;
        break;
      }
      ok = track_and_print(tracker, bgr, width, height, frames++ * (1.0 / fps)); /* as VideoFile times them */
    }
  }
  free(bgr);
  /* Closing finishes the frames in flight and reports a node's failure, if any. */
  if (dde_tracker_close(tracker) != DDE_OK) {
    fprintf(stderr, "track_frames: %s\n", dde_last_error());
    ok = 0;
  }
  dde_tracker_destroy(tracker);
  fprintf(stderr, "track_frames: %lld frames\n", frames);
  return ok ? 0 : 1;
}
