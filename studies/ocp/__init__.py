"""OCP studies: the terminal transfer and NMPC, the painting OCPs."""
