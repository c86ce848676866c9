"""A plugin module that fails at import, as a buggy third-party plugin would."""
raise ImportError("this plugin needs the 'frobnicate' package, which is not installed")
