# Algorithm 1: add incremental nodes until e = sum |x - x^N| < tol or max_increments.
# Keys: max_increments, tol (null: grow to max_increments), zeta (logistic | softplus), feature_scale
# (scale of the random W_e, beta_e), seed.  Defaults: the library's (idmp.IDMP), via pipeline/config.py.
