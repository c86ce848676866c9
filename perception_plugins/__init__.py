"""Built-in perception frontends, registered through the ``mirror.perception`` entry points."""
