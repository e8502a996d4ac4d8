"""Pixel agents for the navigation arenas: the thesis's CNN (direct and active imitation), Nature
DQN with fixed and adaptive target updates, and DQN with reward shaping from demonstrations.
``touchline reproduce navigation`` regenerates docs/results/navigation.md (``reproduce``: the
experiments; ``page``: the page)."""
