"""``python -m trinocular``: print the loaded library and its version."""
import trinocular

print(f"trinocular {trinocular.version()} ({trinocular.build_features()}) from {trinocular.library_path}")
