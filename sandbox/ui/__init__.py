"""The live window's ImGui panels; each draws from the engine and acts only through the
command layer (`sandbox.workbench`), so what a click does is tested without a window."""
