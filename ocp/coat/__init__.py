"""The coat-optimal OCP: the film in the objective, the robot's dynamics and limits as rows."""
