"""The harness's one exception, in its own module: the harness is natively compiled, and a compiled module
cannot define a subclass of a built-in exception."""


class LockstepError(RuntimeError):
    """The lockstep broke (a node did not answer a SYNC): the run fails with this message."""
