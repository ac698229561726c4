# apps: the ttsim CLI.
