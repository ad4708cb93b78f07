"""The deployment nodes (estimator, policy, live saliency) and the stack launcher; their cores live in a1_core."""
