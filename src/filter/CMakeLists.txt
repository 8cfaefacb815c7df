# Stage library: see DESIGN.md. Filled in as the stage is built.
