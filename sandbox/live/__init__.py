"""The live window: the moderngl-window app (`app`), the command layer its panels and keys act
through (`workbench`), the timeline editor's drags and edits (`timeline_editor`), the clock,
the key table (`shortcuts`), the free camera and the ImGui panels (`ui/`)."""
