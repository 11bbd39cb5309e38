# The paper's solver: our own dense BFGS with a strong-Wolfe line search over the loss family.
rave_add_plugin(bfgs SOURCES bfgs_plugin.cpp)
