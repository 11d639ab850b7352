"""Command-line interface: thin typer wrappers over the library; no logic of its own."""
