# random30: the paper's environment, redrawn (see make_paper_maps.py); seed 13656, the first of 20000 tried whose k = 0 row is the paper's
image: random30.pgm
mode: trinary
resolution: 1.0
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
