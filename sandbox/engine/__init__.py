"""The one path for a frame at time t: `engine.Engine` loads a project (scenes, shaders,
presets, music) and renders a frame of it; `offline` renders a fixed-step sequence of them
(`sandbox render`). The live window, `play`, `still` and the release's checks all call it."""
