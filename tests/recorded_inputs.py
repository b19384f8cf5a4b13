"""What an ONNX-backed estimator feeds its session, for tests that check the batches."""

import contextlib


@contextlib.contextmanager
def recorded_inputs(estimator):
    """While in the block, the input array of each `estimator.session.run` call, in order
    (the session still runs)."""
    session, inputs = estimator.session, []

    class Recording:
        def run(self, names, feeds):
            inputs.append(next(iter(feeds.values())))
            return session.run(names, feeds)

    estimator.session = Recording()
    try:
        yield inputs
    finally:
        estimator.session = session
