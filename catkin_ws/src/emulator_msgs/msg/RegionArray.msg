Region[] regions
