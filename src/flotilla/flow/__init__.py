"""Wind and current fields: mean wind profile, gust spectra and their random components, current
profile."""
