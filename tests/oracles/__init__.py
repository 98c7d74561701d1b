"""Independent references the tests compare against (published numbers, slow
or separately derived models); nothing here imports the generated code."""
