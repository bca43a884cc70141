"""MIDI controllers in the live window: the input ports (`ports`) and what their messages do to
parameters (`controls`); the mappings file is `sandbox.files.midi_map`."""
