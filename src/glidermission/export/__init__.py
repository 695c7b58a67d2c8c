"""Stage 4a: mission files for vehicles, ground stations and GIS."""
