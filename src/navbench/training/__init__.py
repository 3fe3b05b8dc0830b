"""Training learned policies with Stable-Baselines3: the typed configuration and its YAML
files, the training loop and its run state, callbacks, the warm start from demonstrations, and
sweeps over seeds and hyperparameters."""
