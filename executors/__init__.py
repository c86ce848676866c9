"""Built-in executors, registered through the ``mirror.executors`` entry points."""
