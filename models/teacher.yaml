# Teacher labels on the expressive pool ($DDE_DATA_DIR/expressive, issue 29): which clips the
# regressors learn from and which stay out as checks. Made by
#   build/dde label map                 # the MediaPipe mesh -> 68-point map, measured (build/teacher/teacher.txt)
#   build/dde label clips               # the train clips' frames -> build/teacher/frames/FOLDER__CLIP/
#   build/dde fit --images build/teacher/frames --split all --one-identity-per-folder --out build/teacher.ddefit
# and read by `dde train --teacher-fits build/teacher.ddefit` (models/dde.md). The sample clips
# (videos/cap12_edit, cap13_edit2) are never in this pool.
every: 4            # every 4th frame with a face: neighbouring frames are near copies
face_size: 220      # crops are downscaled so the face's landmark box is at most this many pixels
min_confidence: 0.2 # a frame whose teachers disagree everywhere is left out
clips:
  train:
    - dagan/driving.mp4
    - headgan/driving.mp4
    - liveportrait-source/s18.mp4
    - liveportrait-source/s29.mp4
    - liveportrait-source/s32.mp4
    - lrs3/0Fi83BHQsMA_00002.mp4
    - lrs3/PbgB2TaYhio_00007.mp4
    - lrs3/QoT0S2vu9m4_00002.mp4
    - mead/M003_level_1_disgusted_015.mp4
    - mead/M030_level_3_angry_016.mp4
    - mead/W036_level_3_happy_007.mp4
    - mead/W040_level_3_happy_029.mp4
    - py-feat/face_noface.mov
    - py-feat/noface_face.mov
    - py-feat/single_face.mp4
    - sadtalker/WDA_AlexandriaOcasioCortez_000.mp4
    - video-retalking/1.mp4
    - video-retalking/2.mp4
    - video-retalking/4.mp4
    - video-retalking/5.mp4
  check:            # never trained on: the held-out checks of score_expr_set.py (models/dde.md)
    - liveportrait-source/s20.mp4
    - lrs3/OzA6jRYjVQs_00004.mp4
    - mead/M026_level_3_disgusted_018.mp4
    - mead/W023_level_2_surprised_010.mp4
    - py-feat/WolfgangLanger_Pexels.mp4
    - sadtalker/WDA_KatieHill_000.mp4
    - tpsmm/driving.mp4
    - video-retalking/3.mp4
