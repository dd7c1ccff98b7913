"""Control studies: the law, the strata and the chapter-7 scenarios in closed loop."""
