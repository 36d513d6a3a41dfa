"""Reading files: the one table reader and the file kinds it reads (parallaxes, image
pairs, layouts), and strip manifests."""
