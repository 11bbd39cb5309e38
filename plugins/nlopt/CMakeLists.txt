# Robust ego-velocity with NLopt (gradient-based L-BFGS / SLSQP or derivative-free BOBYQA /
# Nelder-Mead), for comparison with our own BFGS.
rave_add_plugin(nlopt SOURCES nlopt_plugin.cpp LIBRARIES NLopt::nlopt)
