"""GL plumbing over moderngl: shader sources, driver logs, programs, bake targets."""
