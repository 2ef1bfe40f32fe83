"""What runs when a saved object of ours is restored, after its proxy has brought its
properties up to date. The workbench's GUI adds the view providers that a file saved
without the GUI lacks: features never import the GUI, and this module imports nothing, so
the GUI registers at start-up without loading the features."""

_hooks = []


def add(hook):
    """Have hook(obj) called with every restored object of ours (once, however often added)."""
    if hook not in _hooks:
        _hooks.append(hook)


def run(obj):
    for hook in _hooks:
        hook(obj)
