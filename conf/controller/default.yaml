# The controllers that execute the planned skills on the simulated arm (stage `simulate`), and every
# gain.  Typed by pipeline/config.py (ControllerConfig), whose defaults are the library's
# (idmp.control: Envelope, NNGains, PDController, ComputedTorqueController); the law is
# idmp/control/controllers.py, derived in docs/controller.md:
#   tau = M^(q_d) alpha' + C^(q_d, q_d') alpha + G^(q_d) + K_tau delta + F(e) - tau^_e + W^T S(z) + tau_r
#   e = q_d - q, alpha = q_d' + Lambda e, delta = alpha - q',  W' = Gamma_s (S delta^T - K_s W)   (32), (44)
# methods (default: all): pd | computed_torque | adaptive_nn (fixed lattice, fresh per trajectory)
#          | incremental_nn (network carried from one trajectory to the next)
#          | incremental_nn_scratch (same controller, empty network every trajectory: the comparison)
# envelope: v0, vinf (rad), kappa (1/s; below nn.Lambda), k1, k2: -k1 v(t) <= e <= k2 v(t)
# nn: Lambda, K_tau, k_b, xi_max, gamma, k_s, robust_u, robust_varpi, widths, add_radius,
#     normalise_gamma, s_min, n_lattice (adaptive_nn: lattice points per input)
# pd: kp, kd, gravity_compensation;  computed_torque: kp, kd
