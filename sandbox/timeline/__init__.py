"""The seekable event calendar: scenes, events and the world state as a pure function of time.

`sandbox.files.scenes` loads scene files into a `calendar.Timeline`; `Timeline.evaluate(t)`
gives a `state.WorldState`; `formations.fleet_instance_matrices` turns a fleet's state into
per-ship model matrices. `kinds/` holds one record per object kind, which the calendar, the
scenes' validation, the export and the player's generated tables iterate.
"""
