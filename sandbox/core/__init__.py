"""The bottom layer: errors with `path:line`, atomic writes, TOML reading with positions,
progress lines, parameter declarations and their registry, and the `Project` (its folders and
its music file). Nothing here knows of GL, ImGui, the timeline or the files' meaning."""
