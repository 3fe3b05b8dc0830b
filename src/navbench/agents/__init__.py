"""Controllers that choose actions from observations: the scripted gap follower, and learned
policies loaded for evaluation (their training is in :mod:`navbench.training`)."""
