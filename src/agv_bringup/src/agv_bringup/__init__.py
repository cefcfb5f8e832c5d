"""agv_bringup core: robot description helpers, evaluation of recorded runs and the report."""
