"""Post-flight analysis: metrics of a recording, plots (matplotlib Agg) and a Markdown report."""

from learn_hil.analysis.flight import analyze_recording

__all__ = ["analyze_recording"]
