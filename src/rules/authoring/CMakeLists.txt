# Rule authoring tools (rules test | fmt | lint): filled in as they are built.
