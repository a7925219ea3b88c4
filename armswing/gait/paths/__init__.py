"""Path families: the quartic, B-splines, the instants."""
