"""Demo datasets: collection, crash-safe HDF5 writer, torch-free reader, pictures."""
