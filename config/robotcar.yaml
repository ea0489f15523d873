# evigrid configuration: robotcar. Every key is optional; an absent key keeps its default.
# Unknown keys are errors (a misspelt key never silently keeps a default).

general:
  # Log level: trace, debug, info, warn, error or off. --log-level overrides it.
  log_level: info
  # Worker threads for the flow graph and parallel loops; 0 uses every core. --threads overrides it.
  threads: 0
