"""Commands that make and control motions: ``law``, ``tune``, ``simulate``, ``ocp``."""
