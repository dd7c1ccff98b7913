"""spraybench ocp: control laws, controllers, simulation, OCP transcriptions, solvers."""
