"""Vehicle half of the simulation core: parameters, double-track model, integration."""
