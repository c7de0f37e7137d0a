"""Tables and figures regenerated from results."""
