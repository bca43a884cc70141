"""`sandbox release`: the final intro, a native Linux player built from the person's project.

`inputs` loads and checks the project (the same problems as `sandbox check` refuse it), `data`
turns the loaded project into C data (one part per concern, each from its `data_*` module),
`compile` builds the C player in `sandbox/player/` with the system's gcc.
"""
