# DMP (1)-(5) and DMP+: n_kernels, spring K, damper D (critically damped: D = 2 sqrt(K)), phase decay o (3),
# placement (time | random), overlap (sets the kernel widths), scaling (diagonal as printed | none
# (Pastor 2009) | rotation (Ginesi 2021)), seed, truncation (DMP+ k_t).
# Every default is the library's own (idmp.DMP, idmp.DMPPlus), read by the schema in pipeline/config.py;
# override here or on the command line (dmp.n_kernels=5).
