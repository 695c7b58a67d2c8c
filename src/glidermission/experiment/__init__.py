"""The paper's experiments, reproduced on the bundled maps."""
