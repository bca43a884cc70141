"""Error console: every current problem as `path:line: message` with the offending line.

It shows what the engine reports right now, so an error disappears the frame after it is fixed.
"""

from __future__ import annotations

from collections.abc import Sequence

from imgui_bundle import imgui

from sandbox.core.errors import Problem

ERROR = imgui.ImVec4(1.0, 0.45, 0.4, 1.0)
SOURCE = imgui.ImVec4(0.7, 0.7, 0.7, 1.0)
OK = imgui.ImVec4(0.5, 0.9, 0.5, 1.0)


def draw_console(problems: Sequence[Problem], reloads: Sequence[str], notice: str) -> None:
    """One frame of the console window; `reloads` is what the last file change rebuilt."""
    if imgui.begin("Console")[0]:
        _body(problems, reloads, notice)
    imgui.end()


def _body(problems: Sequence[Problem], reloads: Sequence[str], notice: str) -> None:
    if not problems:
        imgui.text_colored(OK, "no problems")
    for problem in problems:
        imgui.text_colored(ERROR, str(problem))
        if problem.source_line:
            imgui.text_colored(SOURCE, f"    {problem.source_line.strip()}")
    if reloads:
        imgui.separator()
        imgui.text_disabled("last reload: " + ", ".join(reloads))
    if notice:
        imgui.text_disabled(notice)
