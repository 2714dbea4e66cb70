# The real-time harness veloce-rt-harness lands with its issue.
