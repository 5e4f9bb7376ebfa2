# The layer order (docs/architecture.md): the project libraries each layer may include and link.
# The one table both checks read: lincov_mc_add_layer() refuses, at configure time, a DEPS entry
# lincov_mc::X that is not listed here; tests/layering/check_layering.py fails on an #include
# <lincov_mc/X/...> in a layer's sources that is not listed (and on the same DEPS, as written).
set(LINCOV_MC_LAYERS core truth flight systems montecarlo lincov validation studies)
set(LINCOV_MC_LAYER_DEPS_core "")
set(LINCOV_MC_LAYER_DEPS_truth "core")
set(LINCOV_MC_LAYER_DEPS_flight "core")
set(LINCOV_MC_LAYER_DEPS_systems "core;truth;flight")
set(LINCOV_MC_LAYER_DEPS_montecarlo "core")
set(LINCOV_MC_LAYER_DEPS_lincov "core")
set(LINCOV_MC_LAYER_DEPS_validation "core;montecarlo;lincov")
# studies/: analyses that compose scenarios, systems and engines (the sweep); above the engines.
set(LINCOV_MC_LAYER_DEPS_studies "core;systems;lincov;validation")
