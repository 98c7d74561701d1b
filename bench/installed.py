"""The benchmarks measure the installed, compiled package: a script's main()
checks for it first, so a missing build names the cure."""


def require_installed_package():
    try:
        import bikemodels._native.eigen  # noqa: F401  (compiled at pip install)
    except ImportError as exc:
        raise SystemExit(f"bench: the installed, compiled bikemodels is needed ({exc}); "
                         "run `make bench` (it pip-installs the package into .venv)") from None
