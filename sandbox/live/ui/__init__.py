"""The live window's ImGui side. The panels draw from the engine and act only through the
command layer (`sandbox.live.workbench`), so what a click does is tested without a window;
`panel_ui` runs a frame of them, `layout` docks them around the intro's view (`view`), and
`imgui_renderer` / `imgui_input` connect Dear ImGui to moderngl and moderngl-window."""
