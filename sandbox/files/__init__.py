"""The project's files, without GL: presets and scene files read and validated (`presets`,
`scenes`), edited in place keeping their comments (`scene_edit`, the one edit layer),
the loaded scenes kept current across edits and saves (`scene_session`), and the watcher
that queues saves for the frame (`watch`)."""
