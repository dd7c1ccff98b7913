"""Commands on the paint film: ``coat``."""
