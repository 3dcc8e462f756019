# pipeline.processing.preprocess.AlignParams (the schema itself, with its defaults and their meaning): cleaning,
# zero-phase low-pass, idle trim, resampling, derivatives.  Override here or on the command line
# (align.n_samples=200).
