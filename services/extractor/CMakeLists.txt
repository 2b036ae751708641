# (filled in by the integration step)
