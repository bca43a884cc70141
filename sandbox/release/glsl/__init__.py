"""The release's GLSL minifier: conditionals resolved (`conditionals`), dead code pruned
(`prune`), identifiers renamed (`rename`, with the reserved words of `names`) over the
shaders split into units (`units`); `minify` runs the steps in order."""
