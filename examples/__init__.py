"""Examples of plug-in learners (run from the repository root: ``examples.MODULE:Class``)."""
