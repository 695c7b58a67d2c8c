"""The use cases: plan, simulate, fly and the experiments compose the stages; the CLI calls them."""
