"""Validation of a found tire against a reference tire: curves and time histories beyond the OMC."""
