"""Generated model code (see manifest files)."""
